"""The onboard runtime: runs any registered follower on the car at its control rate.

``runtime`` (the loop, swaps, watchdog), ``rate`` (absolute deadlines),
``mux`` (priorities, timeouts, slew limits), ``worker`` (a follower in its own
process), ``link`` + ``protocol`` + ``calibration`` (the board over serial),
``sources`` (camera, simulated car), ``sensor_stream`` (the simulated car's
camera stream), ``simcar`` (the simulated car behind the real link),
``firmware_core`` (the firmware's C core on this machine), ``control``
(zenoh), ``runlog`` (MCAP), ``live_view`` (Foxglove).  It imports
``followers`` and ``vehicle_model`` only, except ``eval_adapter``: the
simulated car's scenario world, the drive-log replay and a run as a
trajectory with its metrics, which come from ``eval``.  Importing this
package imports none of its modules.
"""
