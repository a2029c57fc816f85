"""terrain-speed: proactive, learned speed planning for a skid-steer UGV on changing terrain."""

__version__ = "0.1.0"
