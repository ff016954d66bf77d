"""Python client of the continuum-roadmap HTTP API v1 (standard library only).

    from roadmap_client import RoadmapClient, PlanRequest, ConfigId, Point, Sphere, Options
    client = RoadmapClient("http://127.0.0.1:8080")
    answer = client.plan(PlanRequest(ConfigId(123456789), Point(0.1, 0.2, 0.3),
                                     obstacles=[Sphere([0.0, 0.1, 0.25], 0.05)]))
    print(answer.status, answer.cost, len(answer.waypoints))

A store of several robots: client.robots() lists them; RoadmapClient(url, robot="arm-b") or
client.for_robot("arm-b") asks one of them, or plan(request, robot="arm-b") for one call.

Obstacles: Sphere, Box, Capsule, Points (checked when made: InvalidRequest names the field), or Obstacle
(any JSON, unchecked).

An arm has 1 to 5 sections: robot_sections(client.roadmap().robot) (or RoadmapInfo.sections) reads either
form of a robot description into one Section per section; backbone(sections, lengths) is the kinematics of
docs/spec.md 1; joint_names(n), config_id and config_ordinals the trajectory's names and the ids' mixed radix.
"""
from .client import RoadmapClient
from .errors import ApiError, InvalidRequest, RoadmapError, TransportError
from .models import (DEFAULT_TOLERANCE_DEG, Arc, ConfigId, ConfigLengths, DirectedGoal, FkAnswer, Health, Obstacle,
                     Options, PlanAnswer, PlanRequest, PlanStats, Point, ReachAnswer, RoadmapInfo, RobotInfo, SceneInfo, TipFrame,
                     Trajectory, TrajectoryOptions, TrajectoryPoint, Waypoint)
from .obstacles import MAX_OBSTACLES, MAX_POINTS, Box, Capsule, Points, Sphere
from .robot import (MAX_SECTIONS, Section, backbone, config_id, config_ordinals, joint_names, robot_sections,
                    section_discretization)

__version__ = "1.0.0"
__all__ = ["RoadmapClient", "ApiError", "InvalidRequest", "RoadmapError", "TransportError", "Arc", "Box", "Capsule",
           "ConfigId", "ConfigLengths", "FkAnswer", "Health", "MAX_OBSTACLES", "MAX_POINTS", "Obstacle", "Options",
           "PlanAnswer", "PlanRequest", "PlanStats", "Point", "Points", "RoadmapInfo", "RobotInfo", "SceneInfo", "Sphere",
           "Trajectory", "TrajectoryOptions", "TrajectoryPoint", "Waypoint", "DEFAULT_TOLERANCE_DEG", "DirectedGoal", "ReachAnswer",
           "TipFrame", "MAX_SECTIONS", "Section", "backbone", "config_id", "config_ordinals", "joint_names",
           "robot_sections", "section_discretization"]
