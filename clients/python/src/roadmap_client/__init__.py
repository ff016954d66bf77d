"""Python client of the continuum-roadmap HTTP API v1 (standard library only).

    from roadmap_client import RoadmapClient, PlanRequest, ConfigId, Point, Sphere, Options
    client = RoadmapClient("http://127.0.0.1:8080")
    answer = client.plan(PlanRequest(ConfigId(123456789), Point(0.1, 0.2, 0.3),
                                     obstacles=[Sphere([0.0, 0.1, 0.25], 0.05)]))
    print(answer.status, answer.cost, len(answer.waypoints))
"""
from .client import RoadmapClient
from .errors import ApiError, RoadmapError, TransportError
from .models import (Arc, ConfigId, ConfigLengths, FkAnswer, Health, Obstacle, Options, PlanAnswer, PlanRequest,
                     PlanStats, Point, RoadmapInfo, Sphere, Trajectory, TrajectoryOptions, TrajectoryPoint, Waypoint)

__version__ = "1.0.0"
__all__ = ["RoadmapClient", "ApiError", "RoadmapError", "TransportError", "Arc", "ConfigId", "ConfigLengths",
           "FkAnswer", "Health", "Obstacle", "Options", "PlanAnswer", "PlanRequest", "PlanStats", "Point", "RoadmapInfo",
           "Sphere", "Trajectory", "TrajectoryOptions", "TrajectoryPoint", "Waypoint"]
