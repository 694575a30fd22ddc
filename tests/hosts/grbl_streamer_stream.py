"""Stream a GRBL program with grbl-streamer (the GRBL sender behind gerbil), as a user would:
connect (it soft-resets GRBL and waits for the banner), load the file, stream it with
character counting, poll `?` five times a second, and answer the `M0` hold with cycle start
(`~`), as the operator does after cutting the wire.

Two settings differ from grbl-streamer's defaults, for GRBL 1.1 itself:
- its receive-buffer size is 128; GRBL's ring buffer of RX_BUFFER_SIZE 128 holds 127 bytes, so
  a full 128 would lose one: set to 127, as GRBL's own stream.py counts;
- its polling thread also asks `$G`, whose GRBL 1.1 answer `[GC:...]` its reader takes for a
  `$#` line and fails to parse: the script polls `?` itself;
- its streaming state has no lock: `job_run()` called from the script's thread while the reader
  thread handles `ok`s can skip a line (seen on a loaded machine: a bend stroke never sent).
  The job is started from the reader thread instead, in the callback that follows an `ok`.

usage: python3 grbl_streamer_stream.py PORT BAUD PROGRAM
Exit 0 when the whole program was acknowledged and the machine is idle; 1 otherwise.
"""

import sys
import time

from grbl_streamer import GrblStreamer

TIMEOUT_S = 120


def main():
    port, baud, path = sys.argv[1], int(sys.argv[2]), sys.argv[3]
    events = {"boot": 0, "error": [], "alarm": []}
    job = {"start": False, "started": False}

    def callback(event, *data):
        if event == "on_rx_buffer_percent" and job["start"] and not job["started"]:
            # Called by the reader thread at the end of its `ok` handling.
            job["started"] = True
            g.job_run()
        elif event == "on_boot":
            events["boot"] += 1
        elif event == "on_error":
            events["error"].append(" ".join(str(d) for d in data))
        elif event == "on_alarm":
            events["alarm"].append(" ".join(str(d) for d in data))

    g = GrblStreamer(callback)
    g.cnect(port, baud)
    until = time.time() + TIMEOUT_S
    while not g.is_connected():
        if time.time() > until:
            sys.exit("grbl-streamer: GRBL never booted")
        time.sleep(0.05)
    time.sleep(1.0)  # both banners (port open, soft reset) and their `$$` are answered
    g._rx_buffer_size = 127
    g.incremental_streaming = False
    g.load_file(path)
    job["start"] = True
    g._iface.write("\n")  # its `ok` starts the job in the reader thread
    holds = 0
    while True:
        if time.time() > until:
            sys.exit("grbl-streamer: the job did not finish in time")
        if events["error"] or events["alarm"]:
            sys.exit("grbl-streamer: {} {}".format(events["error"], events["alarm"]))
        g._iface.write("?")
        time.sleep(0.2)
        if g.cmode and g.cmode.startswith("Hold"):
            holds += 1
            g.resume()
        elif job["started"] and g.job_finished and g.cmode == "Idle":
            break
    g.disconnect()
    print("grbl-streamer: job done, {} hold(s) resumed".format(holds))


if __name__ == "__main__":
    main()
