#!/usr/bin/python3
"""ntrfc-station against ntrfc-lab as programs (issue 16): the paper's 1P scenario with the rate
profile from the station over the authenticated UDP master link, the Net F/T emulator behind the
plant, and the station's control socket: a datagram with a wrong token is refused, the right one
presses the emergency stop and the board's supervisor stops the arm.

  station_lab.py NTRFC_LAB NTRFC_STATION SOURCE_DIR
"""
import json
import socket
import subprocess
import sys
import tempfile
import time
from pathlib import Path

lab_bin, station_bin, src = sys.argv[1], sys.argv[2], Path(sys.argv[3])
cfg = src / "board/merlin-linux/config/1p_desk.toml"
link = [f"--master.key_file={src / 'tests/data/master_test.key'}", "--master.local_port=49401", "--master.station_port=49402"]
failures = []


def check(ok, what):
    print(("ok   " if ok else "FAIL ") + what)
    if not ok:
        failures.append(what)


with tempfile.TemporaryDirectory() as tmp:
    token_file = Path(tmp) / "token"
    lab = subprocess.Popen([lab_bin, "--board", str(cfg), "--scenario", str(src / "host-sim/scenarios/1p_paper.toml"),
                            "--station=external", "--duration", "5.5", "--json", "--telemetry.address="] + link,
                           stdout=subprocess.PIPE, text=True)
    time.sleep(0.2)
    station = subprocess.Popen([station_bin, "--board", str(cfg), f"--input=scripted:{src / 'tools/station/profiles/1p_paper.toml'}",
                                "--duration", "6", "--json", "--control-port", "49403", "--token-file", str(token_file)] + link,
                               stdout=subprocess.PIPE, text=True)
    # At 4.5 s, into the steady contact (contact at about 2 s, settled 0.8 s later): the dashboard's
    # e-stop, first with a wrong token.
    time.sleep(4.3)
    token = token_file.read_text().strip()
    check(len(token) == 64 and (token_file.stat().st_mode & 0o777) == 0o600, "the token file: 64 hex digits, mode 0600")
    ctl = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    ctl.settimeout(2)
    replies = []
    for msg in ("0" * 64 + " estop", token + " jump", token + " estop"):
        ctl.sendto(msg.encode(), ("127.0.0.1", 49403))
        replies.append(ctl.recv(256).decode())
    check(replies == ["refused: bad token", 'refused: unknown action "jump" (estop, release, reset)', "ok estop"], f"control replies {replies}")
    lab_out, _ = lab.communicate(timeout=30)
    st_out, _ = station.communicate(timeout=30)
    r, s = json.loads(lab_out), json.loads(st_out)
    print("lab:", lab_out.strip())
    print("station:", st_out.strip())
    f, fx = r["F_M_mean_last_500"], r["F_expected"]
    check(f is not None and abs(f - fx) <= 0.01 * abs(fx), f"steady force {f} N within 1% of xdot_C/K_F {fx:.4f} N")
    check(abs(r["xdot_C"] - 0.1) < 1e-4, f"the station's rate reached the board: {r['xdot_C']} m/s")
    # The board holds an e-stop until a station is heard; the profile's reset arms it when the
    # station came up after the bring-up (and is not needed when before), never refused.
    check(r["resets"] <= 1 and r["resets_refused"] == 0 and s["resets"] == 1 and r["running_ticks"] > 3000,
          f"the arm ran {r['running_ticks']} ticks (resets {r['resets']}, refused {r['resets_refused']})")
    check(r["supervisor"] == "emergency stop" and r["supervisor_reason"] == "emergency stop input",
          f"the dashboard's e-stop stopped the arm: {r['supervisor']} ({r['supervisor_reason']})")
    check(s["estops"] == 1 and s["control_accepted"] == 1 and s["control_refused"] == 2, "the station counted 1 e-stop, 1 accepted, 2 refused")
    check(r["commands"] > 2000 and r["forged"] == 0 and r["foreign"] == 0, f"{r['commands']} authentic commands, none forged or foreign")
    check(s["reflections"] > 2000 and s["reflections_refused"] == 0, f"{s['reflections']} authentic reflections at the station")
sys.exit(1 if failures else 0)
