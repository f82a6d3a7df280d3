#!/usr/bin/python3
"""Independent peer: a pymodbus client drives a shot on the simulated dispenser using only the
published register table (dispenser.csv), reads the exceptions for bad requests, and sees the
dispenser.drop_response fault: no reply, yet the shot was poured exactly once.
Usage: pymodbus_peer_test.py CELLSIM TABLE_DIR"""
import csv
import logging
import os
import re
import sys
import time

from pymodbus.client import ModbusSerialClient, ModbusTcpClient

sys.path.insert(0, os.path.dirname(__file__))
from cellsim_process import Cellsim  # noqa: E402

logging.getLogger("pymodbus").setLevel(logging.CRITICAL)


class Table:
    def __init__(self, path):
        with open(path) as f:
            self.rows = {r["name"]: r for r in csv.DictReader(f)}

    def address(self, name):
        return int(self.rows[name]["address"])

    def magic(self, name, what):
        return int(re.search(r"(0x[0-9A-Fa-f]+) " + what, self.rows[name]["description"]).group(1), 16)

    def encode(self, name, value):
        raw = round(value / float(self.rows[name]["scale"]))
        if int(self.rows[name]["words"]) == 2:
            return [(raw >> 16) & 0xFFFF, raw & 0xFFFF]
        return [raw & 0xFFFF]

    def decode(self, name, words):
        row = self.rows[name]
        raw = (words[0] << 16 | words[1]) if int(row["words"]) == 2 else words[0]
        return raw * float(row["scale"])


def read(client, table, name):
    words = int(table.rows[name]["words"])
    r = client.read_holding_registers(table.address(name), words, slave=1)
    assert not r.isError(), (name, r)
    return table.decode(name, r.registers)


def write(client, table, name, value):
    r = client.write_registers(table.address(name), table.encode(name, value), slave=1)
    return r


def shots(sim):
    with open(sim.path("dispenser_shots.csv")) as f:
        return list(csv.DictReader(f))


def pour(client, t, shot_id, volume_ul):
    for name, value in [("ratio_a_centiparts", 1), ("ratio_b_centiparts", 1),
                        ("shot_volume_ul", volume_ul), ("flow_rate_ul_per_s", 20000), ("shot_id", shot_id)]:
        r = write(client, t, name, value)
        assert not r.isError(), (name, r)
    return write(client, t, "command", t.magic("command", "start shot"))


def main():
    cellsim, table_dir = sys.argv[1], sys.argv[2]
    t = Table(os.path.join(table_dir, "dispenser.csv"))
    with Cellsim(cellsim, "--time-scale", "20") as sim:
        client = ModbusTcpClient("127.0.0.1", port=sim.endpoints["dispenser"]["tcp"]["port"], timeout=2)
        assert client.connect()
        assert read(client, t, "device_type") == 0x4450
        before = read(client, t, "reservoir_a_ul")
        r = pour(client, t, 1, 30000)
        assert not r.isError(), r
        deadline = time.time() + 10
        while read(client, t, "state") != 0 or read(client, t, "last_shot_id") != 1:
            assert time.time() < deadline, "shot did not finish"
            time.sleep(0.02)
        dispensed = read(client, t, "shot_dispensed_ul")
        assert abs(dispensed - 30000) <= 30 * 0.005 * 1000, dispensed  # within 0.5 %
        assert abs(before - read(client, t, "reservoir_a_ul") - 15000) <= 75
        # The same shot id again (a retry after a lost reply) pours nothing.
        assert not pour(client, t, 1, 30000).isError()
        # A second shot would start at once (state leaves idle) and count; neither happens.
        assert read(client, t, "state") == 0 and read(client, t, "shot_counter") == 1
        # Exceptions for bad requests.
        r = client.read_holding_registers(1000, 1, slave=1)
        assert r.isError() and r.exception_code == 2, r
        r = client.write_register(t.address("state"), 1, slave=1)
        assert r.isError() and r.exception_code == 2, r
        r = client.write_registers(t.address("shot_volume_ul"), t.encode("shot_volume_ul", 10), slave=1)
        assert r.isError() and r.exception_code == 3, r
        r = client.read_input_registers(0, 1, slave=1)
        assert r.isError() and r.exception_code == 1, r
        client.close()
        rows = shots(sim)  # cellsim writes a shot's row when it ends, before its state is idle
        assert len(rows) == 1 and rows[0]["shot_id"] == "1", rows
        assert abs(float(rows[0]["a_ul"]) + float(rows[0]["b_ul"]) - 30000) < 1, rows
    print("shot driven from the published table; exceptions 1, 2, 3 read back")

    with Cellsim(cellsim, "--time-scale", "20", "--faults", "dispenser.drop_response=1") as sim:
        port = sim.endpoints["dispenser"]["tcp"]["port"]
        for name, value in [("shot_id", 5), ("command", t.magic("command", "start shot"))]:
            client = ModbusTcpClient("127.0.0.1", port=port, timeout=1, retries=1)
            assert client.connect()
            r = write(client, t, name, value)
            assert r.isError(), "drop_response=1 must lose every reply"
            client.close()
        deadline = time.time() + 5
        while not shots(sim):
            assert time.time() < deadline, "the request whose reply was dropped must still run"
            time.sleep(0.05)
        assert shots(sim)[0]["shot_id"] == "5"
    print("dispenser.drop_response: replies lost, requests still executed")

    # Modbus RTU: both devices on one pty line, by unit id; the tilt table homes and moves.
    # (pyserial cannot set even parity on a Linux pty, EINVAL; a pty ignores parity anyway.)
    tilt = Table(os.path.join(table_dir, "tilt_table.csv"))
    with Cellsim(cellsim, "--time-scale", "20") as sim:
        rtu = sim.endpoints["modbus_rtu"]
        client = ModbusSerialClient(method="rtu", port=rtu["link"], baudrate=rtu["baud"], parity="N",
                                    bytesize=8, stopbits=1, timeout=1)
        assert client.connect()
        units = rtu["units"]
        assert client.read_holding_registers(0, 1, slave=units["dispenser"]).registers == [0x4450]
        assert client.read_holding_registers(0, 1, slave=units["tilt"]).registers == [0x5454]
        command = tilt.address("command")
        assert not client.write_register(command, tilt.magic("command", "home"), slave=units["tilt"]).isError()
        deadline = time.time() + 10  # homing takes 1 device second; wait for the homed flag
        while not client.read_holding_registers(tilt.address("flags"), 1, slave=units["tilt"]).registers[0] & 1:
            assert time.time() < deadline, "the tilt table did not home"
            time.sleep(0.02)
        assert not client.write_register(tilt.address("target_cdeg"), 1500, slave=units["tilt"]).isError()
        assert not client.write_register(command, tilt.magic("command", "move"), slave=units["tilt"]).isError()
        deadline = time.time() + 5
        while client.read_holding_registers(tilt.address("state"), 1, slave=units["tilt"]).registers != [0]:
            assert time.time() < deadline
            time.sleep(0.05)
        angle = client.read_holding_registers(tilt.address("angle_cdeg"), 1, slave=units["tilt"]).registers[0]
        assert angle == 1500, angle
        r = client.read_holding_registers(0, 1, slave=9)  # nobody answers for an unknown unit
        assert r.isError(), r
        client.close()
        with open(sim.path("tilt_moves.csv")) as f:
            moves = list(csv.DictReader(f))
        assert [m["kind"] for m in moves] == ["home", "move"], moves
        assert abs(float(moves[1]["to_deg"]) - 15.0) < 0.01, moves
    print("RTU line: units 1 and 2 answer, unknown unit silent, tilt move logged")


if __name__ == "__main__":
    main()
