#!/usr/bin/env python3
"""celld's resident memory and idle CPU with every device polled.

    bench/cell/idle_bench.py BUILD_DIR [--seconds 60] [--time-scale 1] [--batch]

Starts `celld --sim` (cellsim behind the real drivers: the printer link, the dispenser's
keep-alive status poll every 0.25 s and the table's every 0.2 s, on the shared line), waits until
it is ready, then samples /proc for --seconds of wall time: celld's VmRSS (and VmHWM, its peak)
and the CPU it used (utime + stime) as a share of one core, beside cellsim's. With --batch a
submitted but not started batch is held (the API and planned-finish bookkeeping loaded too).
"""
import argparse, json, os, shutil, signal, subprocess, sys, tempfile, time, urllib.request

HERE = os.path.dirname(os.path.abspath(__file__))
JOB = os.path.join(HERE, "..", "..", "tests", "cell", "data", "sample_job")


def proc_status(pid, key):
    with open("/proc/%d/status" % pid) as f:
        for line in f:
            if line.startswith(key + ":"):
                return int(line.split()[1])  # kB
    return 0


def cpu_ticks(pid):
    with open("/proc/%d/stat" % pid) as f:
        fields = f.read().rsplit(")", 1)[1].split()
    return int(fields[11]) + int(fields[12])  # utime + stime, after the state field


def main():
    p = argparse.ArgumentParser()
    p.add_argument("build")
    p.add_argument("--seconds", type=float, default=60)
    p.add_argument("--time-scale", type=float, default=1)
    p.add_argument("--batch", action="store_true")
    a = p.parse_args()
    state = tempfile.mkdtemp(prefix="flexcast-idle-")
    celld = subprocess.Popen([os.path.join(a.build, "cell", "celld"), "--sim", "--state-dir", state,
                              "--listen", "127.0.0.1:0", "--time-scale", str(a.time_scale)],
                             stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True)
    port = None
    for line in celld.stdout:
        event = json.loads(line)
        if event.get("type") == "celld":
            port = event["port"]
            break
    drain = subprocess.Popen(["cat"], stdin=celld.stdout, stdout=subprocess.DEVNULL)
    token = open(os.path.join(state, "token")).read().strip()

    def request(method, path, body=None):
        req = urllib.request.Request("http://127.0.0.1:%d%s" % (port, path), method=method,
                                     data=None if body is None else json.dumps(body).encode(),
                                     headers={"Authorization": "Bearer " + token})
        with urllib.request.urlopen(req, timeout=10) as r:
            return json.loads(r.read() or b"null")

    deadline = time.time() + 30
    while not request("GET", "/api/status")["ready"]:
        if time.time() > deadline:
            sys.exit("celld did not get ready")
        time.sleep(0.1)
    if a.batch:
        request("POST", "/api/batches", {"job_dir": os.path.abspath(JOB), "replicas": 200,
                                          "molds": 8})
    sim_pid = json.load(open(os.path.join(state, "endpoints.json")))["pid"]
    hz = os.sysconf("SC_CLK_TCK")
    time.sleep(2)  # past start-up
    t0, c0, s0 = time.time(), cpu_ticks(celld.pid), cpu_ticks(sim_pid)
    rss = []
    while time.time() - t0 < a.seconds:
        rss.append(proc_status(celld.pid, "VmRSS"))
        time.sleep(1)
    wall = time.time() - t0
    celld_cpu = (cpu_ticks(celld.pid) - c0) / hz / wall
    sim_cpu = (cpu_ticks(sim_pid) - s0) / hz / wall
    devices = request("GET", "/api/devices")
    result = {"seconds": round(wall, 1), "time_scale": a.time_scale, "batch_loaded": a.batch,
              "celld_rss_kb": {"min": min(rss), "max": max(rss)},
              "celld_peak_rss_kb": proc_status(celld.pid, "VmHWM"),
              "celld_cpu_percent_of_a_core": round(100 * celld_cpu, 2),
              "cellsim_cpu_percent_of_a_core": round(100 * sim_cpu, 2),
              "cellsim_rss_kb": proc_status(sim_pid, "VmRSS"),
              "devices": {k: v.get("state") for k, v in devices.items()}}
    celld.send_signal(signal.SIGTERM)
    celld.wait()
    drain.wait()
    try:
        os.kill(sim_pid, signal.SIGTERM)
    except OSError:
        pass
    shutil.rmtree(state, ignore_errors=True)
    print(json.dumps(result, indent=1))


if __name__ == "__main__":
    main()
