"""Reads `srem arm fake-ur` with Universal Robots' own client library (PyPI `ur-rtde`): the
Dashboard and the RTDE stream must read as a controller's do. Run by scripts/arm-interop."""
import sys
import time

import dashboard_client
import rtde_receive

host = sys.argv[1] if len(sys.argv) > 1 else "127.0.0.1"
d = dashboard_client.DashboardClient(host)
d.connect()
assert d.isConnected(), "the Dashboard did not connect"
assert d.robotmode() == "Robotmode: RUNNING", d.robotmode()
assert d.safetystatus() == "Safetystatus: NORMAL", d.safetystatus()
assert d.isInRemoteControl(), "not in remote control"
assert d.programState().startswith("STOPPED"), d.programState()
r = rtde_receive.RTDEReceiveInterface(host, 125.0)
time.sleep(0.5)
assert r.isConnected(), "RTDE did not stream"
pose, q = r.getActualTCPPose(), r.getActualQ()
assert len(pose) == 6 and len(q) == 6, (pose, q)
assert r.getRobotMode() == 7 and r.getSafetyMode() == 1 and r.getRuntimeState() == 1
t0 = r.getTimestamp()
time.sleep(0.2)
assert r.getTimestamp() > t0, "the RTDE timestamp does not advance"
print(f"ur_rtde reads the fake: tcp {[round(v, 4) for v in pose]}, q {[round(v, 4) for v in q]}")
r.disconnect()
d.disconnect()
