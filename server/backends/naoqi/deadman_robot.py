"""polinav's dead-man: a tiny module that runs ON the Pepper and stops the base when the laptop
goes silent (a Wi-Fi drop), because NAOqi itself never does: a moveTo runs on to its target and a
`move`/`moveToward` velocity holds until the next command, however long the link is gone.

It talks only to the robot's own ALMemory and ALMotion (no service of its own: a service
registered by a script on the robot listens on an address of the robot that the laptop may not
reach, and its calls would not share NAOqi's connection). While the server is connected it writes
`polinav/DeadmanFeed` = [n, timeout_s] a few times a second (n counts up; -1: released, the
server's clean exit). When n has not changed for timeout_s robot seconds, this module calls
`ALMotion.stopMove()` (once per silence). Every 0.25 s it writes `polinav/DeadmanStatus` =
[heartbeat, trips, timeout_s, python version], so the server and `check_robot` see that it runs
(and on which Python). It never moves the robot.

Copy it to the robot and start it there (NAOqi 2.5: Python 2.7 and its qi; 2.9: Python 3):

    scp server/backends/naoqi/deadman_robot.py nao@PEPPER_IP:
    ssh nao@PEPPER_IP 'python deadman_robot.py --self-test'     # the rule on the robot's Python
    ssh nao@PEPPER_IP 'nohup python deadman_robot.py > deadman.log 2>&1 &'

Only the standard library and qi: nothing to install on the robot. Python 2.7 and 3 alike (run
under 2.7.18 by tests/test_naoqi_deadman_py27.py where an interpreter is at hand). qi is imported
in `main` only, so `--self-test` runs anywhere. `--time-scale N` is for the project's fake robot
run N times faster (1 on a robot).
"""
import argparse
import platform
import signal
import sys
import threading
import time

FEED_KEY = "polinav/DeadmanFeed"
STATUS_KEY = "polinav/DeadmanStatus"
CHECK_S = 0.05       # robot s between two looks at the feed
STATUS_S = 0.25      # robot s between two status writes
_clock = getattr(time, "monotonic", time.time)   # Python 2.7 has no monotonic


class Deadman(object):
    """The rule, apart from qi: `seen(feed, now)` each look; True when the base must stop now."""

    def __init__(self):
        self.last_n, self.last_change, self.timeout, self.tripped, self.trips = None, 0.0, 1.0, False, 0

    def seen(self, feed, now):
        try:
            n, timeout = int(feed[0]), float(feed[1])
        except (TypeError, ValueError, IndexError):
            n, timeout = None, self.timeout     # never fed (or a value we do not know): disarmed
        if n != self.last_n:
            self.last_n, self.last_change, self.timeout, self.tripped = n, now, max(0.1, timeout), False
            return False
        armed = n is not None and n >= 0
        if armed and not self.tripped and now - self.last_change > self.timeout:
            self.tripped, self.trips = True, self.trips + 1
            return True
        return False


# (feed, look time, must stop now): one stop per silence, re-armed by a new feed, never armed by a
# released (-1), missing or unreadable feed
SELF_TEST = [(None, 0.0, False), (None, 5.0, False), ([1, 1.0], 10.0, False), ([1, 1.0], 10.9, False),
             ([1, 1.0], 11.1, True), ([1, 1.0], 11.5, False), ([2, 1.0], 12.0, False), ([2, 1.0], 13.2, True),
             ([-1, 1.0], 14.0, False), ([-1, 1.0], 20.0, False), (["x"], 21.0, False), ([3, 0.5], 22.0, False),
             ([3, 0.5], 22.6, True)]


def self_test():
    """The rule on the cases above, on this interpreter: a list of what failed (empty: all right)."""
    rule, failed = Deadman(), []
    for feed, now, expected in SELF_TEST:
        if rule.seen(feed, now) != expected:
            failed.append("feed %r at %.1f s: expected %s" % (feed, now, expected))
    if rule.trips != 3:
        failed.append("%d stops counted, expected 3" % rule.trips)
    return failed


def main(argv=None):
    ap = argparse.ArgumentParser(description="polinav's dead-man (run it on the robot)")
    ap.add_argument("--qi-url", default="tcp://127.0.0.1:9559", help="the robot's NAOqi (on the robot)")
    ap.add_argument("--time-scale", type=float, default=1.0, help="the fake robot's time scale (1 on a robot)")
    ap.add_argument("--self-test", action="store_true", help="check the rule on this Python and exit (no robot)")
    args = ap.parse_args(argv)
    if args.self_test:
        failed = self_test()
        print("polinav dead-man self-test on Python %s: %s" % (platform.python_version(),
                                                               "ok" if not failed else "; ".join(failed)))
        return 1 if failed else 0
    import qi   # here: the rule and its self-test need no qi

    session = qi.Session()
    session.connect(args.qi_url)
    memory, motion = session.service("ALMemory"), session.service("ALMotion")
    rule = Deadman()
    done = threading.Event()
    for sig in (signal.SIGINT, signal.SIGTERM):
        signal.signal(sig, lambda *_: done.set())
    print("polinav dead-man running on " + args.qi_url)
    sys.stdout.flush()
    beat, next_status = 0, 0.0
    try:
        while not done.is_set():
            now = _clock() * args.time_scale
            try:
                feed = memory.getData(FEED_KEY)
            except RuntimeError:          # the key does not exist until a server fed it once
                feed = None
            if rule.seen(feed, now):
                try:
                    motion.stopMove()
                except RuntimeError as exc:
                    print("polinav dead-man: stopMove failed: %s" % exc)
                print("polinav dead-man: no word from the laptop for %.1f s: stopped the base" % rule.timeout)
                sys.stdout.flush()
            if now >= next_status:
                beat, next_status = beat + 1, now + STATUS_S
                memory.insertData(STATUS_KEY, [beat, rule.trips, rule.timeout, platform.python_version()])
            time.sleep(CHECK_S / args.time_scale)
    finally:
        session.close()
    return 0


if __name__ == "__main__":
    sys.exit(main())
