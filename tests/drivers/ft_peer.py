"""Shared pieces of the F/T driver's python peers: two Lawicel adapters on one virtual bus
over pseudo-terminals, an ATI Net CAN OEM sensor emulated on python-can's slcan bus, the
listener process, and the expected wrench computed here (independently of the C++ code).
"""
import math
import os
import random
import select
import struct
import subprocess
import threading
import time
import tty

import can


def paths():
    build = os.environ.get("CFID_BUILD_DIR", "build")
    return {
        "driver": os.path.join(build, "bin", "cfid-ft-driver"),
        "cfid": os.path.join(build, "bin", "cfid"),
        "listen": os.path.join(build, "tests", "cfid-test-ft-listen"),
    }


class VirtualBus:
    """Two slcan adapters (pty pairs) on one CAN bus. Each side's transmit commands are
    acknowledged ('z') and forwarded to the other side as received frames; set-up commands
    get '\\r'. `inject_to_b(text)` writes raw adapter output (BEL, junk) to side B."""

    def __init__(self):
        self.ends = []
        for _ in range(2):
            master, slave = os.openpty()
            tty.setraw(slave)
            tty.setraw(master)
            self.ends.append({"master": master, "slave": slave, "path": os.ttyname(slave), "buf": b""})
        self.lock = threading.Lock()
        self.commands = [[], []]
        self.stop = False
        self.thread = threading.Thread(target=self._run, daemon=True)
        self.thread.start()

    @property
    def path_a(self):
        return self.ends[0]["path"]

    @property
    def path_b(self):
        return self.ends[1]["path"]

    def inject_to_b(self, data):
        with self.lock:
            os.write(self.ends[1]["master"], data)

    def _reply(self, side, data):
        with self.lock:
            os.write(self.ends[side]["master"], data)

    def _line(self, side, line):
        other = 1 - side
        self.commands[side].append(line)
        if not line:
            self._reply(side, b"\r")
        elif line[:1] in (b"t", b"r"):
            self._reply(side, b"z\r")
            self._reply(other, line + b"\r")
        elif line[:1] in (b"T", b"R"):
            self._reply(side, b"Z\r")
            self._reply(other, line + b"\r")
        elif line == b"V":
            self._reply(side, b"V1013\r")
        elif line == b"F":
            self._reply(side, b"F00\r")
        else:  # S0..S8, O, L, C, Z0/Z1, ...
            self._reply(side, b"\r")

    def _run(self):
        masters = [e["master"] for e in self.ends]
        while not self.stop:
            ready, _, _ = select.select(masters, [], [], 0.05)
            for fd in ready:
                side = masters.index(fd)
                try:
                    data = os.read(fd, 4096)
                except OSError:
                    continue
                end = self.ends[side]
                end["buf"] += data
                while b"\r" in end["buf"]:
                    line, end["buf"] = end["buf"].split(b"\r", 1)
                    self._line(side, line)

    def close(self):
        self.stop = True
        self.thread.join(1)


def float32(x):
    return struct.unpack(">f", struct.pack(">f", x))[0]


def test_calibration(seed=4):
    """A calibration with cross coupling and values float32 cannot hold exactly."""
    rnd = random.Random(seed)
    m = []
    for r in range(6):
        row = []
        for c in range(6):
            diag = 10000.0 if r < 3 else 500.0
            v = diag * (1 + 0.1 * rnd.uniform(-1, 1)) if r == c else diag * 0.04 * rnd.uniform(-1, 1)
            row.append(float32(v + rnd.random() * 1e-3))
        m.append(row)
    return m, 1000000, 1000000


class AtiSensor:
    """An ATI Net CAN OEM board on python-can's slcan bus. Answers gauge polls with the
    next gauges of `gauge_source(k)` (two frames) and the start-up reads; `faults` maps a
    poll index to a misbehaviour."""

    def __init__(self, channel, base_id, matrix, cpf, cpt, gauge_source, serial=b"FT4711", fw=(3, 2, 1234)):
        self.bus = can.Bus(interface="slcan", channel=channel, bitrate=1000000, sleep_after_open=0)
        self.base = base_id
        self.matrix, self.cpf, self.cpt = matrix, cpf, cpt
        self.gauge_source = gauge_source
        self.serial, self.fw = serial, fw
        self.sent = []  # (poll index, gauges, status, complete) in order
        self.polls = 0
        self.faults = {}
        self.late = None  # a second frame held back by a "late_second" fault
        self.requests = []
        self.stop = False
        self.thread = threading.Thread(target=self._run, daemon=True)
        self.thread.start()

    def _send(self, opcode, data, arbitration_id=None):
        msg = can.Message(arbitration_id=(self.base << 4 | opcode) if arbitration_id is None else arbitration_id,
                          is_extended_id=False, data=data)
        self.bus.send(msg)

    def _gauges(self, k):
        g, status = self.gauge_source(k)
        fault = self.faults.get(k)
        if self.late is not None:  # the previous reply's second frame, after this poll came
            self._send(1, self.late)
            self.late = None
        first = struct.pack(">Hhhh", status, g[0], g[2], g[4])
        second = struct.pack(">hhh", g[1], g[3], g[5])
        if fault == "stray":
            self._send(0, b"\x01\x02", arbitration_id=0x123)
        if fault == "unknown_opcode":
            self._send(0xA, b"\x00\x11")
        if fault == "wrong_dlc":
            self._send(0, first[:7])
            self._send(1, second)
            self.sent.append((k, g, status, "wrong_dlc"))
            return
        self._send(0, first)
        if fault == "drop_second":
            self.sent.append((k, g, status, "incomplete"))
            return
        if fault == "late_second":  # sent once the next poll has come
            self.late = second
            self.sent.append((k, g, status, "complete"))
            return
        self._send(1, second)
        self.sent.append((k, g, status, "complete"))

    def _run(self):
        while not self.stop:
            msg = self.bus.recv(timeout=0.05)
            if msg is None or msg.is_extended_id or (msg.arbitration_id >> 4) != self.base:
                continue
            op = msg.arbitration_id & 0xF
            self.requests.append((op, bytes(msg.data)))
            if op == 0x0 and msg.dlc == 0:
                self._gauges(self.polls)
                self.polls += 1
            elif op == 0x2 and msg.dlc == 1:
                row = self.matrix[msg.data[0]]
                for k in range(3):
                    self._send(0x2 + k, struct.pack(">ff", row[2 * k], row[2 * k + 1]))
            elif op == 0x5:
                self._send(0x5, self.serial.ljust(8, b"\x00"))
            elif op == 0x7:
                self._send(0x7, struct.pack(">II", self.cpf, self.cpt))
            elif op == 0x8:
                self._send(0x8, bytes([2, 3]))
            elif op == 0xF:
                self._send(0xF, struct.pack(">BBH", *self.fw))

    def close(self):
        self.stop = True
        self.thread.join(1)
        self.bus.shutdown()


def calibrated(matrix, cpf, cpt, g):
    w = [sum(matrix[r][c] * g[c] for c in range(6)) for r in range(6)]
    return [w[i] / (cpf if i < 3 else cpt) for i in range(6)]


def rpy_matrix(roll, pitch, yaw):
    cr, sr, cp, sp, cy, sy = math.cos(roll), math.sin(roll), math.cos(pitch), math.sin(pitch), math.cos(yaw), math.sin(yaw)
    # Rz(yaw) Ry(pitch) Rx(roll)
    return [[cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
            [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
            [-sp, cp * sr, cp * cr]]


def to_object(w_s, R, p):
    """Wrench in S about S's origin -> in B about B's origin; B's pose in S is (R, p)."""
    f, t = w_s[:3], w_s[3:]
    pxf = [p[1] * f[2] - p[2] * f[1], p[2] * f[0] - p[0] * f[2], p[0] * f[1] - p[1] * f[0]]
    t2 = [t[i] - pxf[i] for i in range(3)]
    rt = lambda v: [sum(R[r][c] * v[r] for r in range(3)) for c in range(3)]
    return rt(f) + rt(t2)


class Listener:
    def __init__(self, url, seconds):
        self.proc = subprocess.Popen([paths()["listen"], url, str(seconds)], stdout=subprocess.PIPE, text=True)
        self.wrenches = []
        self.statuses = []
        first = self.proc.stdout.readline()
        assert first.strip() == "READY", first
        self.thread = threading.Thread(target=self._run, daemon=True)
        self.thread.start()

    def _run(self):
        for line in self.proc.stdout:
            parts = line.split()
            if not parts:
                continue
            if parts[0] == "W":
                self.wrenches.append({"seq": int(parts[1]), "utime": int(parts[2]), "status": int(parts[3]),
                                      "w": [float(x) for x in parts[4:10]], "recv": int(parts[10])})
            elif parts[0] == "S":
                head, _, err = line.partition(" | ")
                f = head.split()
                self.statuses.append({"samples": int(f[1]), "frames_received": int(f[2]), "malformed": int(f[3]),
                                      "wrong_dlc": int(f[4]), "unknown_opcodes": int(f[5]), "stray_ids": int(f[6]),
                                      "incomplete": int(f[7]), "stale": int(f[8]), "transport_errors": int(f[9]),
                                      "reconnects": int(f[10]), "sequence_gaps": int(f[11]),
                                      "frames_dropped": int(f[12]), "frames_late": int(f[13]), "connected": f[14] == "1",
                                      "biased": f[15] == "1", "sensor": " ".join(f[16:]), "last_error": err.strip()})

    def close(self):
        self.proc.terminate()
        self.proc.wait(5)
