"""The onboard runtime: runs any registered follower on the car at its control rate.

``runtime`` (the loop, swaps, watchdog), ``rate`` (absolute deadlines),
``mux`` (priorities, timeouts, slew limits), ``worker`` (a follower in its own
process), ``link`` + ``protocol`` + ``calibration`` (the board over serial),
``sources`` (camera, simulated car, drive-log replay), ``simcar`` (the
simulated car behind the real link), ``firmware_core`` (the firmware's C core
on this machine), ``control`` (zenoh), ``runlog`` (MCAP), ``results``
(trajectory and summary).  It sits in ``eval`` because it runs followers and
scenarios; ``followers`` and ``vehicle_model`` never import it, and
importing this package imports none of its modules.
"""
