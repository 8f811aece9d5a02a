"""A Pepper in pybullet: `PepperSim` (world from an occupancy grid, base with NAOqi limits,
lasers, depth camera, head, LEDs, speech log). See docs/sim.md."""
from robot_sim.motion import MoveLimits
from robot_sim.sensors import Scan
from robot_sim.sim import PepperSim, SimFault
from robot_sim.speech import SpeechEvent

__all__ = ["MoveLimits", "PepperSim", "Scan", "SimFault", "SpeechEvent"]
