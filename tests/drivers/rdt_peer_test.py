"""ATI RDT over UDP: a python Net F/T peer streams 36-byte records after the start request;
the driver must publish counts / CpF, CpT exactly, count a gap in the RDT sequence and a
malformed datagram in FT_STATUS, and send the stop command when it exits on SIGTERM."""
import os
import signal
import socket
import struct
import subprocess
import sys
import tempfile
import threading
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import ft_peer  # noqa: E402

URL = "udpm://239.255.76.67:7743?ttl=0"
CPF, CPT = 1000000, 2000000
failures = []


def check(cond, what):
    if not cond:
        failures.append(what)
        print("FAIL:", what)


sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
sock.bind(("127.0.0.1", 0))
port = sock.getsockname()[1]
commands = []
sent = {}  # ft_sequence -> counts


def counts(k):
    return [(k * 37 + 1000 * i) % 200000 - 100000 for i in range(6)]


def serve():
    sock.settimeout(5)
    data, peer = sock.recvfrom(64)
    commands.append(struct.unpack(">HHI", data))
    seq = 0
    for k in range(1000):
        seq += 2 if k == 500 else 1  # one record lost on the wire
        c = counts(k)
        sent[k] = c
        sock.sendto(struct.pack(">III6i", seq, k, 0, *c), peer)
        if k == 700:
            sock.sendto(b"\x00" * 20, peer)  # malformed
        time.sleep(0.001)
    sock.settimeout(5)
    try:
        while True:
            data, _ = sock.recvfrom(64)
            commands.append(struct.unpack(">HHI", data))
            if commands[-1][1] == 0:
                break
    except socket.timeout:
        pass


server = threading.Thread(target=serve, daemon=True)
server.start()
tmp = tempfile.mkdtemp(prefix="cfid-rdt-")
config = os.path.join(tmp, "rdt.yaml")
with open(config, "w") as f:
    f.write(f"transport: {{url: 'rdt:127.0.0.1:{port}', rdt: {{counts_per_force: {CPF}, counts_per_torque: {CPT}}}}}\n"
            "bias: {tare_at_start: false}\n")
listener = ft_peer.Listener(URL, 15)
driver = subprocess.Popen([ft_peer.paths()["driver"], "--config", config, "--lcm-url", URL],
                          stderr=subprocess.PIPE, text=True)
deadline = time.time() + 10
while len(sent) < 1000 and time.time() < deadline:
    time.sleep(0.05)
time.sleep(0.4)
driver.send_signal(signal.SIGTERM)
rc = driver.wait(5)
err = driver.stderr.read()
server.join(6)
time.sleep(0.2)
listener.close()
print(err)
check(rc == 0, f"exit code {rc} after SIGTERM")
check(commands and commands[0] == (0x1234, 0x0002, 0), f"start request {commands[:1]}")
check(any(c[1] == 0 for c in commands[1:]), f"no stop request: {commands}")
ws = listener.wrenches
check(len(ws) >= 990, f"{len(ws)} wrenches for 1000 records")
bad = 0
for i, w in enumerate(ws):
    c = sent.get(i)
    exp = [c[j] / (CPF if j < 3 else CPT) for j in range(6)] if c else None
    if exp is None or any(abs(w["w"][j] - exp[j]) > 1e-12 for j in range(6)):
        bad += 1
check(bad == 0, f"{bad} wrenches differ from counts / CpF, CpT")
st = listener.statuses[-1] if listener.statuses else {}
print("last FT_STATUS:", st)
check(st.get("malformed", 0) == 1, "the 20-byte datagram was not counted as malformed")
check(st.get("samples", 0) >= 990, "FT_STATUS samples")
check(st.get("sequence_gaps", 0) == 1, "the lost record was not counted in sequence_gaps")
print("ok" if not failures else f"{len(failures)} failure(s)")
sys.exit(1 if failures else 0)
