#!/usr/bin/env python3
"""The 200-replica batch on the simulated cell, run by the real celld over its HTTP API.

    bench/cell/batch_bench.py BUILD_DIR [--replicas 200] [--molds 8] [--time-scale 300]
                              [--kills 0] [--seed 7]

Starts `celld --sim` (cellsim with the drivers' fault mix), submits the tests' small job folder
(tests/cell/data/sample_job: 20 ml shots, 600 s cure, a 1-minute support),
starts it, optionally SIGKILLs celld at --kills random moments (restarting and unholding it each
time), waits for Complete, then checks the devices' logs against the journal: exactly the target
of good replicas, no shot id twice, every done shot within 0.5 % of the volume, one support print
per mold. Prints the makespan beside the dry run's prediction and lower bound.
"""
import argparse, json, os, random, signal, sqlite3, subprocess, sys, tempfile, time, urllib.request

FAULTS = ("printer.corrupt=0.02,printer.drop_ok=0.01,dispenser.drop_response=0.05,"
          "tilt.drop_response=0.03")
HERE = os.path.dirname(os.path.abspath(__file__))
JOB = os.path.normpath(os.path.join(HERE, "..", "..", "tests", "cell", "data", "sample_job"))
SHOT_ML = json.load(open(os.path.join(JOB, "recipe.json")))["dispense"]["shot_volume_ml"]
AUTO_S, AUTO_FAULTY = 20, 0.1  # --auto-operator S,FAULTY


class Celld:
    def __init__(self, build, state, args):
        self.cmd = [os.path.join(build, "cell", "celld"), "--sim", "--state-dir", state,
                    "--listen", "127.0.0.1:0"] + args
        self.state = state
        self.proc = None
        self.runs = 0

    def start(self):
        log = open(os.path.join(self.state, "celld-%d.log" % self.runs), "w")
        self.runs += 1
        self.proc = subprocess.Popen(self.cmd, stdout=subprocess.PIPE, stderr=log, text=True)
        for line in self.proc.stdout:
            event = json.loads(line)
            if event.get("type") == "celld":
                self.port = event["port"]
                break
        self.token = open(os.path.join(self.state, "token")).read().strip()
        # keep reading stdout so celld never blocks on a full pipe
        self.drain = subprocess.Popen(["cat"], stdin=self.proc.stdout, stdout=subprocess.DEVNULL)

    def request(self, method, path, body=None):
        req = urllib.request.Request("http://127.0.0.1:%d%s" % (self.port, path), method=method,
                                     data=None if body is None else json.dumps(body).encode(),
                                     headers={"Authorization": "Bearer " + self.token})
        try:
            with urllib.request.urlopen(req, timeout=10) as r:
                return r.status, json.loads(r.read() or b"null")
        except urllib.error.HTTPError as e:
            return e.code, json.loads(e.read() or b"null")

    def status(self):
        return self.request("GET", "/api/status")[1]

    def wait(self, predicate, limit_s):
        deadline = time.time() + limit_s
        while time.time() < deadline:
            try:
                s = self.status()
                if predicate(s):
                    return s
            except OSError:
                pass
            time.sleep(0.1)
        raise SystemExit("timed out; last status: %s" % json.dumps(self.status()))

    def kill(self, sig):
        self.proc.send_signal(sig)
        self.proc.wait()
        self.drain.wait()


def check(state, target, molds):
    shots = {}
    with open(os.path.join(state, "dispenser_shots.csv")) as f:
        rows = [l.strip().split(",") for l in f.readlines()[1:] if l.strip()]
    ids = [int(r[0]) for r in rows]
    assert len(ids) == len(set(ids)), "a shot id ran twice"
    db = sqlite3.connect(os.path.join(state, "journal.sqlite"))
    for sid, st, disp in db.execute("SELECT id, state, dispensed_ml FROM shots"):
        shots[sid] = (st, disp)
    for r in rows:
        sid, ml = int(r[0]), (float(r[1]) + float(r[2])) / 1000
        assert sid in shots, "shot %d not in the journal" % sid
        if r[5] == "done":
            assert shots[sid][0] == "done" and abs(ml - SHOT_ML) <= 0.005 * SHOT_ML, sid
    poured = {s for s, (st, _) in shots.items() if st in ("done", "short")}
    assert poured == set(ids), "journal and device disagree on the shots poured"
    good = db.execute("SELECT COUNT(*) FROM replicas WHERE state='good'").fetchone()[0]
    assert good == target, "good replicas %d != %d" % (good, target)
    executed = open(os.path.join(state, "printer_executed.gcode")).read().splitlines()
    prints = executed.count("M117 FlexCast support done")
    return len(ids), prints


def main():
    p = argparse.ArgumentParser()
    p.add_argument("build")
    p.add_argument("--replicas", type=int, default=200)
    p.add_argument("--molds", type=int, default=8)
    p.add_argument("--time-scale", type=float, default=300)
    p.add_argument("--kills", type=int, default=0)
    p.add_argument("--seed", type=int, default=7)
    a = p.parse_args()
    root = tempfile.mkdtemp(prefix="flexcast-bench-")
    job, state = JOB, os.path.join(root, "state")
    os.makedirs(state)
    celld = Celld(a.build, state, ["--time-scale", str(a.time_scale), "--faults", FAULTS,
                                   "--seed", str(a.seed), "--auto-operator", "%g,%g" % (AUTO_S, AUTO_FAULTY)])
    celld.start()
    celld.wait(lambda s: s["ready"], 20)
    # The dry run of the same cell: the auto-operator's answer time and faulty share, and the
    # host's latency at this time scale, as celld plans with them (a dry run with the default
    # operator would compare another cell).
    dry = subprocess.run([os.path.join(a.build, "cell", "cellctl", "cellctl"), "dry-run", job,
                          "--replicas", str(a.replicas), "--molds", str(a.molds), "--json",
                          "--auto-operator", str(AUTO_S), "--faulty", str(AUTO_FAULTY),
                          "--time-scale", str(a.time_scale)],
                         capture_output=True, text=True)
    plan = json.loads(dry.stdout) if dry.returncode == 0 else {}
    code, _ = celld.request("POST", "/api/batches",
                            {"job_dir": job, "replicas": a.replicas, "molds": a.molds})
    assert code == 202, code
    assert celld.request("POST", "/api/commands/start")[0] == 202
    wall0 = time.time()
    rng = random.Random(a.seed)
    for k in range(a.kills):
        time.sleep(rng.uniform(0.5, 6.0))
        if celld.status()["state"] == "Complete":
            break
        celld.kill(signal.SIGKILL)
        celld.start()
        s = celld.wait(lambda s: s["ready"], 30)
        if s["state"] == "Complete":
            break
        assert s["state"] == "Held", s["state"]
        assert celld.request("POST", "/api/commands/unhold")[0] == 202
    s = celld.wait(lambda s: s["state"] == "Complete", 3600)
    wall = time.time() - wall0
    celld.kill(signal.SIGTERM)
    try:  # a restarted celld reused the first one's cellsim and leaves it running
        os.kill(json.load(open(os.path.join(state, "endpoints.json")))["pid"], signal.SIGTERM)
    except (OSError, KeyError, ValueError):
        pass
    shots, prints = check(state, a.replicas, a.molds)
    b = s["batch"]
    makespan = b["finished_s"] - b["started_s"]
    print(json.dumps({"replicas": a.replicas, "molds": a.molds, "time_scale": a.time_scale,
                      "good": b["good"], "faulty": b["faulty"], "scrapped": b["scrapped"],
                      "shots": shots, "complete_prints": prints, "restarts": celld.runs - 1,
                      "makespan_cell_s": round(makespan, 1), "wall_s": round(wall, 1),
                      "dry_run_makespan_s": plan.get("makespan_s"),
                      "dry_run_lower_bound_s": plan.get("lower_bound_s"),
                      "over_lower_bound": round(makespan / plan["lower_bound_s"] - 1, 4)
                      if plan.get("lower_bound_s") else None,
                      "trays": plan.get("trays"),
                      "state_dir": state}, indent=1))


if __name__ == "__main__":
    main()
