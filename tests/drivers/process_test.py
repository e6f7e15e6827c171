"""cfid-ft-driver as a process: --check, config errors (exit 2, the key named), missing
hardware (exit 1, said plainly), the sim chain over udpm (FT_WRENCH reproduces the CSV,
FT_STATUS at 10 Hz, exit 0 at the end of the file), SIGINT and SIGTERM exit cleanly."""
import os
import signal
import subprocess
import sys
import tempfile
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import ft_peer  # noqa: E402

URL = "udpm://239.255.76.67:7742?ttl=0"
SRC = os.environ.get("CFID_SOURCE_DIR", ".")
DRIVER = ft_peer.paths()["driver"]
W = [2.0, -1.5, 4.0, 0.08, -0.04, 0.03]
failures = []


def check(cond, what):
    if not cond:
        failures.append(what)
        print("FAIL:", what)


def run(args, timeout=20):
    p = subprocess.run([DRIVER] + args, capture_output=True, text=True, timeout=timeout)
    return p.returncode, p.stdout + p.stderr


tmp = tempfile.mkdtemp(prefix="cfid-ft-process-")
csv = os.path.join(tmp, "demo.csv")
with open(csv, "w") as f:
    f.write("t,fx,fy,fz,tx,ty,tz\n")
    for i in range(1500):
        t = i * 0.001
        f.write(f"{t:.3f}," + ",".join(str(0.0 if t < 0.5 else w) for w in W) + "\n")

# --check on the shipped configurations
rc, out = run(["--config", os.path.join(SRC, "config/ft_driver.yaml"), "--check"])
check(rc == 0 and "configuration ok" in out, f"--check of config/ft_driver.yaml: rc {rc}: {out}")
rc, out = run(["--config", os.path.join(SRC, "config/ft_driver_can0.yaml"), "--check"])
check(rc == 0, f"--check of config/ft_driver_can0.yaml: rc {rc}: {out}")

# config errors: exit 2, file:line and the key
bad = os.path.join(tmp, "bad.yaml")
with open(bad, "w") as f:
    f.write("transport: {url: 'sim:demo.csv'}\nsensor:\n  poll_rate_hz: fast\n")
rc, out = run(["--config", bad])
check(rc == 2 and "bad.yaml:3:17" in out and "sensor.poll_rate_hz" in out, f"bad value: rc {rc}: {out}")
with open(bad, "w") as f:
    f.write("transport: {url: 'sim:demo.csv'}\npayload:\n  gripper: {mass: 1, com: [0, 0, 0.1]}\n  objekt: {}\n")
rc, out = run(["--config", bad])
check(rc == 2 and "unknown key 'payload.objekt'" in out, f"unknown key: rc {rc}: {out}")
rc, out = run(["--config", os.path.join(tmp, "missing.yaml")])
check(rc == 2 and "cannot open" in out, f"missing config: rc {rc}: {out}")
rc, out = run(["--config", bad, "--bogus"])
check(rc == 2, f"unknown option: rc {rc}")
with open(bad, "w") as f:
    f.write("transport: {url: 'sim:nothere.csv'}\n")
rc, out = run(["--config", bad])
check(rc == 2 and "nothere.csv" in out, f"missing sim CSV: rc {rc}: {out}")

# missing hardware: exit 1, said plainly
good = os.path.join(tmp, "ft.yaml")
with open(good, "w") as f:
    f.write(f"""transport: {{url: "sim:{csv}"}}
sensor: {{poll_rate_hz: 1000}}
sim: {{lead_in_s: 0.3, bias: [0.4, 0.3, -0.2, 0.01, 0.0, 0.0], gravity: [0, 0, -9.81]}}
bias: {{tare_at_start: true, tare_samples: 200}}
payload: {{gripper: {{mass: 0.7, com: [0.0, 0.01, 0.05]}}}}
gravity: {{source: fixed, fixed: [0, 0, -9.81]}}
frames: {{sensor_to_gripper: {{translation: [0, 0, 0.04], rpy: [0, 0, 0.5]}}}}
""")
rc, out = run(["--config", good, "--transport", "socketcan:can0", "--lcm-url", URL])
check(rc == 1 and ("no CAN support in this kernel" in out or "no such interface" in out), f"socketcan: rc {rc}: {out}")
rc, out = run(["--config", good, "--transport", "slcan:/dev/cfid-nonexistent", "--lcm-url", URL])
check(rc == 1 and "slcan:/dev/cfid-nonexistent: no such device" in out, f"slcan missing: rc {rc}: {out}")

# the sim chain over udpm, to the end of the file
listener = ft_peer.Listener(URL, 10)
t0 = time.time()
rc, out = run(["--config", good, "--lcm-url", URL], timeout=30)
elapsed = time.time() - t0
time.sleep(0.3)
listener.close()
check(rc == 0 and "end of sim:" in out, f"sim run: rc {rc}: {out}")
ws = listener.wrenches
check(len(ws) > 900, f"only {len(ws)} wrenches from a 1.8 s sim at 1 kHz")  # loose: shared CI cores
t_first = ws[0]["utime"] if ws else 0
# inside the constant contact by the clock (sim time 0.3 s lead-in + 0.5 s zeros): 0.9 .. 1.7 s
tail = [w for w in ws if 0.9e6 <= w["utime"] - t_first <= 1.7e6]
check(len(tail) > 300, f"only {len(tail)} wrenches inside the contact window")
for w in tail:
    if max(abs(w["w"][i] - W[i]) for i in range(3)) > 0.03 or max(abs(w["w"][i] - W[i]) for i in range(3, 6)) > 0.002:
        check(False, f"sim wrench {w['w']} differs from the CSV's {W}")
        break
check(all(w["status"] == 12 for w in tail), "BIASED|COMPENSATED expected on compensated samples")
n_status = len(listener.statuses)
check(8 * elapsed * 0.5 <= n_status <= 10 * elapsed + 3, f"{n_status} FT_STATUS in {elapsed:.1f} s (10 Hz expected)")
rates = [s for s in listener.statuses if s["samples"] > 1000]
check(bool(rates) and rates[-1]["biased"], "FT_STATUS: biased after the tare")

# SIGINT and SIGTERM while running: exit 0 within a second
for sig in (signal.SIGINT, signal.SIGTERM):
    p = subprocess.Popen([DRIVER, "--config", good, "--lcm-url", URL, "--transport", f"sim:{csv}"],
                         stderr=subprocess.PIPE, text=True)
    time.sleep(0.8)
    t1 = time.time()
    p.send_signal(sig)
    try:
        rc = p.wait(3)
    except subprocess.TimeoutExpired:
        p.kill()
        rc = None
    err = p.stderr.read()
    check(rc == 0 and "stopped after" in err, f"signal {sig}: rc {rc}: {err}")
    check(time.time() - t1 < 1.0, f"signal {sig}: took {time.time() - t1:.2f} s to exit")

# --realtime: either runs, or fails with a message that says what to grant
rc, out = run(["--config", good, "--lcm-url", URL, "--realtime", "--rt-priority", "10", "--duration", "0.5"])
check(rc == 0 or (rc == 1 and "--realtime" in out), f"--realtime: rc {rc}: {out}")

print("ok" if not failures else f"{len(failures)} failure(s)")
sys.exit(1 if failures else 0)
