"""gymnasium environments of the learning core; importing this package registers their ids."""

from gymnasium.envs.registration import register

register(id="Racer-v0", entry_point="learning.envs.racer:RacerEnv", max_episode_steps=200)
register(id="PointRobotHalfCircle-v0", entry_point="learning.envs.point_robot:PointRobotEnv", max_episode_steps=20)
