#!/usr/bin/python3
"""cellsim as a process: usage errors and exit codes, endpoints.json, the time scale applied to
the printer over its pty, and the printer faults seen by a host through the real pty.
Usage: cellsim_cli_test.py CELLSIM"""
import os
import socket
import subprocess
import sys
import tempfile
import time

import serial

sys.path.insert(0, os.path.dirname(__file__))
from cellsim_process import Cellsim  # noqa: E402


def checksum(text):
    c = 0
    for ch in text.encode():
        c ^= ch
    return c


def framed(n, command):
    body = "N%d %s" % (n, command)
    return ("%s*%d\n" % (body, checksum(body))).encode()


def read_until(port, needle, seconds):
    deadline, text = time.time() + seconds, b""
    while time.time() < deadline:
        text += port.read(max(1, port.in_waiting))
        if needle in text:
            return text
    raise SystemExit("did not see %r within %.1f s; got %r" % (needle, seconds, text[-300:]))


def main():
    cellsim = sys.argv[1]
    with tempfile.TemporaryDirectory() as d:
        for args, code in [([], 1), (["--state-dir", d, "--faults", "printer.corupt=0.1"], 1),
                           (["--state-dir", d, "--time-scale", "0"], 1), (["--state-dir", d, "--bogus"], 1),
                           (["--state-dir", d, "--dispenser-unit", "2"], 1), (["--help"], 0)]:
            rc = subprocess.run([cellsim, *args], capture_output=True, timeout=10).returncode
            assert rc == code, (args, rc)
    print("usage errors exit 1, --help exits 0")

    # A Modbus TCP port already in use is an endpoint that cannot be opened: exit 2, naming the
    # device whose port it is.
    for option in ("--dispenser-port", "--tilt-port"):
        with socket.socket() as taken, tempfile.TemporaryDirectory() as d:
            taken.bind(("127.0.0.1", 0))
            taken.listen()
            busy = taken.getsockname()[1]
            run = subprocess.run([cellsim, "--state-dir", d, option, str(busy)], capture_output=True, timeout=10)
            assert run.returncode == 2, (option, run.returncode, run.stderr)
            device = option[2:-5].encode()  # b"dispenser", b"tilt"
            assert device in run.stderr and b"in use" in run.stderr, run.stderr
            assert not os.path.exists(os.path.join(d, "endpoints.json")), "no endpoints for a cell that is not up"
    print("a Modbus port in use exits 2 and names the device")

    with Cellsim(cellsim, "--time-scale", "600") as sim:
        for key in ("printer", "dispenser", "tilt", "modbus_rtu", "time_scale", "seed"):
            assert key in sim.endpoints, key
        port = serial.Serial(sim.endpoints["printer"]["link"], 115200, timeout=0.2)
        port.write(b"M110 N0\n")
        read_until(port, b"ok\n", 2)
        # A 60 s dwell at time scale 600 takes 0.1 s of wall time.
        start = time.time()
        port.write(framed(1, "G4 S60"))
        read_until(port, b"ok\n", 2)
        elapsed = time.time() - start
        # Never before 0.1 s (60 device s); far under the 60 s of an unscaled dwell, with room
        # for a loaded machine (timings themselves belong to bench/).
        assert 0.08 < elapsed < 20, elapsed
        port.close()
        assert sim.stop() == 0
    with open(sim.path("printer_executed.gcode")) as f:
        assert f.read().split("\n")[-2] == "G4 S60"
    print("time scale 600: G4 S60 took %.3f s; SIGTERM exits 0" % elapsed)

    every_fault = ("printer.corrupt=0.01,printer.drop_ok=0.005,printer.reset_at_line=500,"
                   "printer.thermal_runaway_at_s=60,dispenser.drop_response=0.05,dispenser.stall_at_shot=17,"
                   "dispenser.reservoir_a_ml=300,dispenser.reservoir_b_ml=300,dispenser.ratio_error_at_shot=9,"
                   "tilt.fault_at_move=3,tilt.drop_response=0.01")
    with Cellsim(cellsim, "--faults", every_fault, "--seed", "7") as sim:
        assert sim.endpoints["faults"] == every_fault and sim.endpoints["seed"] == 7
        port = serial.Serial(sim.endpoints["printer"]["link"], 115200, timeout=0.2)
        port.write(b"M115\n")
        read_until(port, b"FIRMWARE_NAME:Marlin", 2)
        port.close()
    print("every fault key combined: cellsim starts and answers")

    with Cellsim(cellsim, "--time-scale", "100", "--faults", "printer.thermal_runaway_at_s=30") as sim:
        port = serial.Serial(sim.endpoints["printer"]["link"], 115200, timeout=0.2)
        read_until(port, b"Error:Thermal Runaway, system stopped! Heater_ID: 0\nError:Printer halted. kill() called!\n", 3)
        port.write(b"M105\n")
        assert port.read(100) == b"", "a halted printer answers nothing"
        port.close()
    print("printer.thermal_runaway_at_s=30 at scale 100: runaway and kill after 0.3 s")

    with Cellsim(cellsim, "--faults", "printer.reset_at_line=3") as sim:
        port = serial.Serial(sim.endpoints["printer"]["link"], 115200, timeout=0.2)
        for n in (1, 2):
            port.write(framed(n, "G92 X%d" % n))
            read_until(port, b"ok\n", 2)
        port.write(framed(3, "G92 X3"))
        read_until(port, b"start\n", 3)
        port.write(framed(1, "G92 X1"))  # numbering starts again after the reboot
        read_until(port, b"ok\n", 2)
        port.close()
    print("printer.reset_at_line=3: rebooted with a start banner, numbering restarted")

    with Cellsim(cellsim, "--faults", "printer.drop_ok=1") as sim:
        port = serial.Serial(sim.endpoints["printer"]["link"], 115200, timeout=0.3)
        port.write(framed(1, "M104 S50"))
        assert b"ok" not in port.read(100)
        port.close()
    with open(sim.path("printer_executed.gcode")) as f:
        assert "M104 S50" in f.read()
    print("printer.drop_ok=1: no ok, command executed")


if __name__ == "__main__":
    main()
