#!/usr/bin/env python3
"""A robot side of the EquivBench robot protocol over a fake arm: the template to wrap a real robot.

Copy this file, replace FakeArm with calls to your robot (or ROS node), keep the Server class: it
holds what every robot side must do (docs/hardware.md): refuse bad frames, other protocol versions,
non-finite or too fast commands and stale sequence numbers without executing them; move only when
ACTIVE; latch the emergency stop until an explicit reset. Needs Debian's python3-zmq and
python3-protobuf, and protoc (protobuf-compiler) to generate the message module once.
"""
import argparse, math, os, subprocess, sys, tempfile, time

import zmq
import zmq.auth.thread


def load_messages(proto_dir):
    """Generates equivbench_robot_pb2 from the .proto with protoc (once per process) and imports it."""
    out = tempfile.mkdtemp(prefix="eb_pb2_")
    subprocess.run(["protoc", f"--proto_path={proto_dir}", f"--python_out={out}",
                    os.path.join(proto_dir, "equivbench_robot.proto")], check=True)
    sys.path.insert(0, out)
    import equivbench_robot_pb2
    return equivbench_robot_pb2


class FakeArm:
    """Grippers that go where they are told, and a camera that sees a fixed square of cloth."""

    def __init__(self, effectors):
        self.positions = [[0.2 * e - 0.1, -0.3, 0.1] for e in range(effectors)]
        self.closed = [False] * effectors

    def reset(self, grippers):  # grippers: the sampled scene's start positions, if any
        for e, g in enumerate(grippers[: len(self.positions)]):
            self.positions[e] = list(g.position)

    def move(self, velocity, duration_s):
        for e, p in enumerate(self.positions):
            for d in range(3):
                p[d] += velocity[3 * e + d] * duration_s

    def capture(self):
        side = 0.3
        return [c for i in range(16) for j in range(16) for c in (-side / 2 + side * i / 15, -side / 2 + side * j / 15, 0.0)]


class Server:
    def __init__(self, pb, arm, name, max_speed):
        self.pb, self.arm, self.name, self.max_speed = pb, arm, name, max_speed
        self.lifecycle, self.estopped, self.last_seq, self.refused = pb.UNCONFIGURED, False, 0, 0

    def handle(self, frame):
        pb = self.pb
        rep = pb.Reply(ok=True)
        try:
            req = pb.Request.FromString(frame)
        except Exception:
            req = None
        if req is None:
            self.refuse(rep, f"not a robot protocol message ({len(frame)} bytes)")
        elif req.protocol != pb.VERSION_CURRENT:
            self.refuse(rep, f"protocol version {req.protocol} is not served here; this robot speaks version {pb.VERSION_CURRENT}")
        else:
            body = req.WhichOneof("body") or "none"
            getattr(self, "on_" + body, lambda req, rep: self.refuse(rep, f"{body}: not served by this robot side"))(req, rep)
        rep.lifecycle, rep.estopped, rep.server_time_s = self.lifecycle, self.estopped, time.monotonic()
        if not rep.ok:
            self.refused += 1
            print("fake_arm: refused:", rep.error, file=sys.stderr, flush=True)
        return rep.SerializeToString()

    def refuse(self, rep, why):
        rep.Clear()
        rep.ok, rep.error = False, why

    # Teleop (recording demonstrations) would answer with the operator's device: rep.teleop.velocity
    # (E*3 m/s), rep.teleop.closed (E) and rep.teleop.done; this arm has no device, so Hello leaves
    # can_teleop false and the request falls to the refusal above.

    def on_none(self, req, rep):
        self.refuse(rep, "the request has no body")

    def on_hello(self, req, rep):
        self.lifecycle = self.pb.INACTIVE
        h = rep.hello
        h.robot, h.effectors, h.can_reset, h.realtime = self.name, len(self.arm.positions), True, False
        h.limits.max_speed, h.limits.watchdog_ms = self.max_speed, 200
        h.limits.workspace_min.extend([-2, -2, 0])
        h.limits.workspace_max.extend([2, 2, 2])

    def on_start_episode(self, req, rep):
        if self.estopped:
            return self.refuse(rep, "the emergency stop is latched; reset it first")
        if self.lifecycle != self.pb.INACTIVE:
            return self.refuse(rep, "an episode is running; stop it first" if self.lifecycle == self.pb.ACTIVE else "say Hello first")
        self.arm.reset(req.start_episode.scene.grippers)
        self.lifecycle, self.last_seq = self.pb.ACTIVE, 0

    def on_observe(self, req, rep):
        if self.lifecycle != self.pb.ACTIVE:
            return self.refuse(rep, "observe: no episode is running")
        o = rep.observation
        o.capture_time_s = time.monotonic()
        o.points.extend(self.arm.capture())
        o.ee_pos.extend([c for p in self.arm.positions for c in p])
        o.gripper.extend([1.0 if c else 0.0 for c in self.arm.closed])

    def on_command(self, req, rep):
        c, n = req.command, len(self.arm.positions)
        if self.estopped:
            return self.refuse(rep, "command refused: the emergency stop is latched")
        if self.lifecycle != self.pb.ACTIVE:
            return self.refuse(rep, "command refused: no episode is running (motion only when active)")
        if len(c.velocity) != 3 * n or len(c.closed) != n:
            return self.refuse(rep, f"command: expected {3 * n} velocity components and {n} gripper states")
        for i, v in enumerate(c.velocity):
            if not math.isfinite(v) or abs(v) > self.max_speed:
                return self.refuse(rep, f"command: velocity component {i} = {v} is not finite or exceeds {self.max_speed} m/s")
        if not 0 < c.duration_s <= 10:
            return self.refuse(rep, "command: duration_s must be in (0, 10] s")
        if c.seq <= self.last_seq:
            return self.refuse(rep, f"command seq {c.seq} is not after {self.last_seq}; stale or replayed")
        self.last_seq = c.seq
        self.arm.closed = list(c.closed)
        self.arm.move(c.velocity, c.duration_s)
        rep.command.seq = c.seq

    def on_stop_episode(self, req, rep):
        if self.lifecycle != self.pb.ACTIVE:
            return self.refuse(rep, "stop_episode: no episode is running")
        self.lifecycle = self.pb.INACTIVE

    def on_emergency_stop(self, req, rep):
        self.estopped = True
        if self.lifecycle == self.pb.ACTIVE:
            self.lifecycle = self.pb.INACTIVE

    def on_reset_emergency_stop(self, req, rep):
        self.estopped = False

    def on_heartbeat(self, req, rep):
        h = rep.heartbeat
        h.robot, h.refused = self.name, self.refused
        h.gripper_positions.extend([c for p in self.arm.positions for c in p])


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--endpoint", default="tcp://127.0.0.1:5555")
    ap.add_argument("--proto-dir", default=os.path.join(os.path.dirname(__file__), "../../backends/remote/proto"))
    ap.add_argument("--effectors", type=int, default=2)
    ap.add_argument("--max-speed", type=float, default=1.0)
    ap.add_argument("--curve-secret", help="this robot's NAME.key_secret (equivbench robot-keys); needed off loopback")
    ap.add_argument("--authorized-keys", help="directory of the client public keys (*.key) to admit")
    args = ap.parse_args()
    pb = load_messages(args.proto_dir)
    ctx = zmq.Context()
    sock = ctx.socket(zmq.REP)
    if args.curve_secret:  # CURVE: encrypt, and admit only the authorized clients (docs/hardware.md section 2)
        auth = zmq.auth.thread.ThreadAuthenticator(ctx)
        auth.start()
        auth.configure_curve(domain="*", location=args.authorized_keys)
        sock.curve_publickey, sock.curve_secretkey = zmq.auth.load_certificate(args.curve_secret)
        sock.curve_server = True
    elif not args.endpoint.startswith(("tcp://127.", "tcp://localhost:", "ipc://")):
        sys.exit(f"fake_arm: {args.endpoint} is not loopback; give --curve-secret and --authorized-keys")
    sock.bind(args.endpoint)
    server = Server(pb, FakeArm(args.effectors), "fake-arm", args.max_speed)
    # the same ready line as the reference server: tests and scripts read the bound port from it
    print(f"fake_arm: serving protocol {pb.VERSION_CURRENT} on {sock.getsockopt_string(zmq.LAST_ENDPOINT)}", file=sys.stderr, flush=True)
    try:
        while True:
            sock.send(server.handle(sock.recv()))
    except KeyboardInterrupt:
        pass


if __name__ == "__main__":
    main()
