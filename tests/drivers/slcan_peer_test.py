"""The independent peer: python-can's slcan bus on a pseudo-terminal emulates an ATI Net CAN
OEM sensor (gauge polls answered with two frames, calibration rows, counts per unit, serial,
firmware) with known gauges; cfid-ft-driver talks to it through a second pty (both are
slcan adapters on one virtual bus). The driver must publish the wrench computed here from
the gauges, the float32 calibration, the configured bias and frames, within 1e-6 relative;
injected faults must be counted in FT_STATUS and flagged, never crash the driver."""
import math
import os
import signal
import subprocess
import sys
import tempfile
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import ft_peer  # noqa: E402

URL = "udpm://239.255.76.67:7741?ttl=0"
BASE_ID = 2
BIAS = [0.25, -0.5, 1.0, 0.01, -0.02, 0.005]
FRAME_T = [0.0, 0.0, 0.05]
FRAME_RPY = [0.0, 0.0, math.pi / 2]
OBJ_T = [0.1, 0.0, 0.0]


def gauges(k):
    g = [int(12000 * math.sin(0.05 * k + 1.3 * i)) for i in range(6)]
    status = 0x8001 if k == 40 else 0  # one sample with the watchdog-reset error
    return g, status


def main():
    matrix, cpf, cpt = ft_peer.test_calibration()
    bus = ft_peer.VirtualBus()
    sensor = ft_peer.AtiSensor(bus.path_a, BASE_ID, matrix, cpf, cpt, gauges)
    sensor.faults = {60: "stray", 70: "unknown_opcode", 80: "wrong_dlc", 90: "drop_second", 100: "late_second",
                     110: "late_second"}
    tmp = tempfile.mkdtemp(prefix="cfid-slcan-peer-")
    config = os.path.join(tmp, "ft.yaml")
    with open(config, "w") as f:
        f.write(f"""transport: {{url: "slcan:{bus.path_b}", slcan: {{bitrate: 1000000, reply_timeout_ms: 1000}}}}
sensor: {{base_id: {BASE_ID}, poll_rate_hz: 100, info_timeout_ms: 500, calibration: from_sensor}}
bias: {{tare_at_start: false, initial: {BIAS}}}
frames:
  sensor_to_gripper: {{translation: {FRAME_T}, rpy: {FRAME_RPY}}}
  gripper_to_object: {{translation: {OBJ_T}}}
status_rate_hz: 10
""")
    listener = ft_peer.Listener(URL, 30)
    driver = subprocess.Popen([ft_peer.paths()["driver"], "--config", config, "--lcm-url", URL],
                              stderr=subprocess.PIPE, text=True)
    failures = []
    try:
        deadline = time.time() + 20
        while sensor.polls < 130 and time.time() < deadline and driver.poll() is None:
            time.sleep(0.05)
        bus.inject_to_b(b"\a")               # the adapter reports an error
        bus.inject_to_b(b"garbage-line\r")   # and babbles
        time.sleep(0.5)
        if driver.poll() is not None:
            failures.append(f"driver died early, rc {driver.returncode}")
        driver.send_signal(signal.SIGTERM)
        rc = driver.wait(5)
        err = driver.stderr.read()
        time.sleep(0.3)
    finally:
        if driver.poll() is None:
            driver.kill()
        listener.close()
        sensor.close()
        bus.close()
    print(err)
    if rc != 0:
        failures.append(f"driver exit code {rc} after SIGTERM (expected 0)")
    if "serial FT4711" not in err or "firmware 3.2.1234" not in err:
        failures.append("serial number / firmware not logged")

    # Start-up reads the driver made: serial, firmware, units, counts, six rows.
    ops = [op for op, _ in sensor.requests]
    for op in (0x5, 0xF, 0x8, 0x7):
        if op not in ops:
            failures.append(f"the driver never sent opcode 0x{op:X}")
    rows = sorted(d[0] for op, d in sensor.requests if op == 0x2)
    if rows != [0, 1, 2, 3, 4, 5]:
        failures.append(f"calibration rows read: {rows}")

    # Expected wrench of every complete answer, in order.
    R = ft_peer.rpy_matrix(*FRAME_RPY)
    p = [FRAME_T[i] + sum(R[i][c] * OBJ_T[c] for c in range(3)) for i in range(3)]
    expected = []
    for k, g, status, kind in sensor.sent:
        if kind != "complete":
            continue
        raw = ft_peer.calibrated(matrix, cpf, cpt, g)
        w_s = [raw[i] - BIAS[i] for i in range(6)]
        expected.append((k, ft_peer.to_object(w_s, R, p), status))

    got = listener.wrenches
    clean = [w for w in got if w["status"] & ~(4 | 16) == 0]  # BIASED and SENSOR_ERROR allowed
    j = 0
    matched = 0
    worst = 0.0
    for w in clean:
        # the next expected sample this wrench equals (answers are in poll order)
        while j < len(expected):
            e = expected[j][1]
            ef, et = math.sqrt(sum(x * x for x in e[:3])), math.sqrt(sum(x * x for x in e[3:]))
            df = math.sqrt(sum((w["w"][i] - e[i]) ** 2 for i in range(3)))
            dt = math.sqrt(sum((w["w"][i] - e[i]) ** 2 for i in range(3, 6)))
            j += 1
            if df <= 1e-6 * ef and dt <= 1e-6 * et:
                worst = max(worst, df / ef, dt / et)
                matched += 1
                if expected[j - 1][2] and not (w["status"] & 16):
                    failures.append("the error status word was not flagged SENSOR_ERROR")
                break
        else:
            failures.append(f"wrench seq {w['seq']} matches no expected sample: {w['w']}")
            break
    print(f"slcan peer: {len(sensor.sent)} polls answered, {len(got)} wrenches received, "
          f"{matched} matched within 1e-6 (worst relative error {worst:.2e})")
    if matched < 100:
        failures.append(f"only {matched} wrenches matched the expected ones")
    if any(not (w["status"] & 4) for w in got):
        failures.append("BIASED missing with an initial bias configured")
    if not any(w["status"] & 32 for w in got):
        failures.append("no INCOMPLETE sample after the dropped second frame")
    # Never a mixed sample: a flagged one (INCOMPLETE, STALE) holds a complete answer's wrench.
    complete = [e[1] for e in expected]
    for w in got:
        if w["status"] & (32 | 2):
            if not any(all(abs(w["w"][i] - e[i]) <= 1e-6 * (1 + abs(e[i])) for i in range(6)) for e in complete):
                failures.append(f"flagged wrench seq {w['seq']} (status {w['status']}) mixes answers: {w['w']}")
                break
    # The late answers (polls 100, 110: the second frame after the next poll) are whole and
    # unflagged, and so are the answers after them.
    for k_late in (100, 101, 110, 111):
        e = next((x[1] for x in expected if x[0] == k_late), None)
        hit = [w for w in got if all(abs(w["w"][i] - e[i]) <= 1e-6 * (1 + abs(e[i])) for i in range(6))] if e else []
        if not any(w["status"] & ~(4 | 16) == 0 for w in hit):
            failures.append(f"the answer to poll {k_late} (late or after a late one) was not published whole and unflagged")
    seqs = [w["seq"] for w in got]
    if seqs != list(range(seqs[0], seqs[0] + len(seqs))):
        failures.append("FT_WRENCH seq has gaps or repeats")

    if not listener.statuses:
        failures.append("no FT_STATUS")
    else:
        st = listener.statuses[-1]
        print("last FT_STATUS:", st)
        for key in ("stray_ids", "unknown_opcodes", "wrong_dlc", "incomplete", "transport_errors"):
            if st[key] < 1:
                failures.append(f"FT_STATUS {key} = {st[key]}, expected >= 1")
        # Lost: the dropped second frame and the first of DLC 7; the late ones are not lost.
        if st["frames_late"] < 2:
            failures.append(f"FT_STATUS frames_late = {st['frames_late']}, expected >= 2")
        if st["frames_dropped"] > 2 + st["stale"] * 2:
            failures.append(f"FT_STATUS frames_dropped = {st['frames_dropped']}: late frames counted as lost?")
        if st["malformed"] < 4:  # stray + opcode + DLC + the garbage line
            failures.append(f"FT_STATUS frames_malformed = {st['malformed']}, expected >= 4")
        if "FT4711" not in st["sensor"]:
            failures.append("FT_STATUS.sensor lacks the serial number")
        rate_ok = any(s["samples"] > 0 for s in listener.statuses)
        if not rate_ok:
            failures.append("FT_STATUS never counted samples")
    if failures:
        print("FAILED:\n  " + "\n  ".join(failures))
        return 1
    print("ok")
    return 0


if __name__ == "__main__":
    sys.exit(main())
