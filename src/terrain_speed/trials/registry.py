"""Every trial kind, registered once, in the order sweeps and their files list them."""

from __future__ import annotations

from terrain_speed.trials.arc import ARC, CRAWL
from terrain_speed.trials.flat import FLAT
from terrain_speed.trials.kind import TrialKind
from terrain_speed.trials.patch import PATCH
from terrain_speed.trials.ramp import DESCENT, RAMP
from terrain_speed.trials.stopping import STOPPING

KINDS: dict[str, TrialKind] = {
    k.name: k for k in (FLAT, RAMP, STOPPING, PATCH, ARC, DESCENT, CRAWL)
}
