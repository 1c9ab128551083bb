"""robot: a hand that executes grasp strategies (dissertation chapters 2, 4, 5).

``HandDriver`` is the interface every strategy talks to; ``MujocoHand`` implements it on a MuJoCo scene
generated from ``transfer``'s ``Hand`` and ``Column``. ``robot`` imports ``transfer``'s types only.
"""

from robot.exceptions import InvalidCommand, RenderError, RobotError

__all__ = ["InvalidCommand", "RenderError", "RobotError"]
