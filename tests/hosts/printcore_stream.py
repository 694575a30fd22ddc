"""Stream a Marlin program with Printrun's printcore (the host behind Pronterface), as a user
would: connect, wait until online, startprint, and answer the firmware's `M0` wait for the user
with `M108` (written straight to the port, as an emergency command: printcore itself sends a
line only after the `ok` of the one before, and `M0`'s `ok` comes only after `M108`).

usage: python3 printcore_stream.py PORT BAUD PROGRAM
Exit 0 when every line was sent and acknowledged; 1 with a message otherwise.
"""

import sys
import threading
import time

from printrun import gcoder
from printrun.printcore import printcore

TIMEOUT_S = 120


def main():
    port, baud, path = sys.argv[1], int(sys.argv[2]), sys.argv[3]
    with open(path) as f:
        lines = f.read().splitlines()
    errors = []
    pauses = []
    lock = threading.Lock()
    p = printcore()

    def on_line(line):
        line = line.strip()
        if line.startswith("Error") and "Resend" not in line:
            # Line-number and checksum errors are followed by a resend: printcore handles them.
            if not ("checksum" in line or "Line Number" in line):
                errors.append(line)
        if "paused for user" in line:
            with lock:
                if not pauses or pauses[-1] != "waiting":
                    pauses.append("waiting")
                    p.printer.write(b"M108\n")

    p.recvcb = on_line
    p.connect(port, baud)
    until = time.time() + TIMEOUT_S
    while not p.online:
        if time.time() > until:
            sys.exit("printcore: the printer never came online")
        time.sleep(0.05)
    p.startprint(gcoder.LightGCode(lines))
    while p.printing:
        if time.time() > until:
            sys.exit("printcore: the print did not finish in time")
        with lock:
            if pauses and pauses[-1] == "waiting":
                pauses[-1] = "released"
        time.sleep(0.05)
    # The last line (printcore's closing `M110 N-1`) is acknowledged before we leave.
    while not p.clear:
        if time.time() > until:
            sys.exit("printcore: no ok for the last line")
        time.sleep(0.05)
    p.disconnect()
    if errors:
        sys.exit("printcore: the firmware reported " + "; ".join(errors))
    print("printcore: sent {} lines, {} pause(s) released".format(len(lines), len(pauses)))


if __name__ == "__main__":
    main()
