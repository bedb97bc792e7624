"""railrough's model-limit observer: what a run reached that the model does not cover.

:class:`Limits` is given every recorded row after the recorder (an observer
of :class:`~railrough.orchestrator.cosim.master.Master`) and says once of
each limit what was reached and what to change.
"""

from __future__ import annotations

from collections import OrderedDict
from typing import Any

import numpy as np

from railrough.components.config import signal_table as signals

__all__ = ["Limits", "WEAR_CHANGE", "VEHICLE"]

#: The wear per passage may change by this fraction of its variation from one block to the next.
WEAR_CHANGE = 0.2
#: The vehicles whose last wear is kept for the comparison (a timetable interpolated linearly has a new one
#: every block).
VEHICLES_KEPT = 64
#: The recorded roles that say which vehicle ran a block (the vehicle's per-block quantities).
VEHICLE = tuple(s.result for s in signals.vehicle_signals() if s.result)


class Limits:
    """Observer of the model's limits in the recorded roles: says once of each what was reached and what to change.

    - ``loss_of_contact``: a wheel left the rail in the block (the linearised
      contact spring is not valid there);
    - ``saturated``: a creepage reached saturation (the patch slides);
    - ``wear``: the wear per passage of one vehicle changed from its block
      before by more than :data:`WEAR_CHANGE` of its variation over the bay
      per block between them (the growth left the regime in which a block can
      hold the wear constant).  The wear of different vehicles (a mix, a
      timetable, a vehicle FMU: the recorded speed, loads or creepages differ)
      differs with the vehicle, which says nothing of the block length: each
      block is compared with the last block of its own vehicle (of the
      :data:`VEHICLES_KEPT` seen last), the change divided by the blocks
      between them.
    """

    def __init__(self, say):
        self._say = say
        self._said: set[str] = set()
        self._wear: OrderedDict[bytes, tuple[np.ndarray, int]] = OrderedDict()  # vehicle -> its last wear, block

    def say(self, kind: str, message: str) -> None:
        if kind not in self._said:
            self._said.add(kind)
            self._say(message)

    def observe(self, row: dict[str, Any], block: int) -> None:
        if np.any(np.asarray(row.get("loss_of_contact", 0.0)) > 0):
            self.say("contact", f"loss of contact in block {block}: a wheel leaves the rail somewhere, where the linearised "
                     "contact spring does not hold; lower the speed or the roughness, or stop the run earlier")
        if np.any(np.asarray(row.get("saturated", 0.0)) > 0):
            self.say("saturation", f"creepage beyond saturation in block {block}: the whole patch slides somewhere, so the wear "
                     "follows the sliding; check the creepages and contact.friction_coefficient")
        wear = row.get("wear")
        if wear is not None and block > 0:
            wear = np.asarray(wear, dtype=float)
            vehicle = b"".join(np.asarray(row[name], dtype=float).tobytes() for name in VEHICLE if name in row)
            if vehicle in self._wear:
                before, then = self._wear[vehicle]
                spread = float(np.ptp(before))
                step = float(np.max(np.abs(wear - before))) / (block - then)
                if spread > 0 and step > WEAR_CHANGE * spread:
                    between = f"from block {then} to block {block}" if block - then == 1 else (
                        f"per block from block {then} to block {block} (the same vehicle)")
                    self.say("wear", f"the wear per passage changed by {step / spread:.0%} of its variation {between}: "
                             "a block holds it constant, so use shorter blocks (run.block) or adaptive ones "
                             "(run.adaptive)")
            self._wear[vehicle] = (wear, block)
            self._wear.move_to_end(vehicle)
            while len(self._wear) > VEHICLES_KEPT:
                self._wear.popitem(last=False)
