"""polinav's audio relay: a tiny module that runs ON the Pepper, for robots where a laptop cannot
register ALAudioDevice's processRemote callback (NAOqi 2.5, libqi-python issue 17: the callback
works when registered on the robot itself, not from an external PC).

It registers the qi service `PolinavAudioRelay` on the robot's own NAOqi, subscribes to
ALAudioDevice remote audio (16 kHz, front microphone: `setClientPreferences(name, 16000, 3, 0)`),
and keeps the last 20 s of int16 mono audio in a ring. The server on the laptop pulls it with
ordinary calls, which work from anywhere: `cursor()` -> the position of the newest sample, and
`read(cursor)` -> `[new_cursor, 16000, base64 of the int16 little-endian samples since cursor]`
(base64 text, because bytes inside a list do not cross every qi version intact).

Copy it to the robot and start it there (NAOqi 2.5: Python 2.7 and its qi; 2.9: Python 3):

    scp server/backends/naoqi/audio_relay.py nao@PEPPER_IP:
    ssh nao@PEPPER_IP python audio_relay.py            # --qi-url tcp://127.0.0.1:9559 by default

The laptop reaches the relay by the endpoints it registers with NAOqi's service directory. Unasked,
qi listens on tcp://127.0.0.1:0 only, which the laptop cannot reach (its 127.0.0.1 is itself), so the
relay listens on every interface (`--listen tcp://0.0.0.0:0`: qi then advertises each of the robot's
addresses, the one the laptop reaches it by among them); give `--listen tcp://ADDRESS:PORT` to
choose one (a firewall's open port, one interface).

then start the server with POLINAV_NAOQI_MICROPHONE=relay (or auto). Only the standard library
and qi: nothing to install on the robot. Python 2.7 and 3 alike (no f-strings, no annotations).
"""
import argparse
import array
import base64
import signal
import sys
import threading
import time

import qi

NAME = "PolinavAudioRelay"
RATE = 16000
KEEP_SAMPLES = 20 * RATE
LISTEN = "tcp://0.0.0.0:0"       # every interface: qi advertises each address (not only 127.0.0.1)


class AudioRelay(object):
    """The ring of recent audio, filled by ALAudioDevice, read by the laptop."""

    def __init__(self):
        self._ring = array.array("h")
        self._end = 0                    # samples received since start (the newest's cursor)
        self._lock = threading.Lock()

    def _on_buffer(self, channels, buffer):
        x = array.array("h")
        x.frombytes(bytes(buffer)) if hasattr(x, "frombytes") else x.fromstring(bytes(buffer))
        if sys.byteorder == "big":
            x.byteswap()
        if int(channels) > 1:
            x = x[0::int(channels)]
        with self._lock:
            self._ring.extend(x)
            self._end += len(x)
            if len(self._ring) > KEEP_SAMPLES:
                del self._ring[:len(self._ring) - KEEP_SAMPLES]

    def cursor(self):
        with self._lock:
            return self._end

    def read(self, cursor):
        """Audio after `cursor` (what is still in the ring), as [new_cursor, rate, base64 text]."""
        with self._lock:
            start = self._end - len(self._ring)
            frm = max(int(cursor), start)
            x = self._ring[frm - start:]
            end = self._end
        if sys.byteorder == "big":
            x.byteswap()
        raw = x.tobytes() if hasattr(x, "tobytes") else x.tostring()
        return [end, RATE, base64.b64encode(raw).decode("ascii")]


# processRemote with the raw buffer declared where this qi can (qi.Buffer, Python 3's qi);
# NAOqi 2.5's Python 2 qi hands it over as a str by itself.
if hasattr(qi, "bind") and hasattr(qi, "Buffer"):
    class RelayService(AudioRelay):
        @qi.bind(qi.Void, paramsType=[qi.Int32, qi.Int32, qi.List(qi.Int32), qi.Buffer])
        def processRemote(self, channels, samples, timestamp, buffer):  # noqa: N802 (NAOqi's name)
            self._on_buffer(channels, buffer)
else:
    class RelayService(AudioRelay):
        def processRemote(self, channels, samples, timestamp, buffer):  # noqa: N802
            self._on_buffer(channels, buffer)


def main(argv=None):
    ap = argparse.ArgumentParser(description="polinav's audio relay (run it on the robot)")
    ap.add_argument("--qi-url", default="tcp://127.0.0.1:9559", help="the robot's NAOqi (on the robot)")
    ap.add_argument("--listen", default=LISTEN, help="where the laptop connects to the relay (default: "
                    "every interface, so qi advertises the robot's own addresses, not only 127.0.0.1)")
    args = ap.parse_args(argv)
    session = qi.Session()
    session.connect(args.qi_url)
    session.listen(args.listen)
    relay = RelayService()
    session.registerService(NAME, relay)
    audio = session.service("ALAudioDevice")
    audio.setClientPreferences(NAME, RATE, 3, 0)
    audio.subscribe(NAME)
    done = threading.Event()
    for sig in (signal.SIGINT, signal.SIGTERM):
        signal.signal(sig, lambda *_: done.set())
    print("polinav audio relay running on " + args.qi_url + ", reachable at " + " ".join(session.endpoints()))
    sys.stdout.flush()
    try:
        while not done.is_set():
            time.sleep(0.2)
    finally:
        try:
            audio.unsubscribe(NAME)
        except RuntimeError:
            pass
        session.close()
    return 0


if __name__ == "__main__":
    sys.exit(main())
