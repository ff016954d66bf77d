// The sensor forms of PUT /v1/scenes/{name} (docs/http.md "Scenes from sensors"): a "depth_image" or a
// "pcd" beside "radius" and "voxel_size", its data as base64 in the JSON or as the raw body.
#pragma once

#include <string>

#include <nlohmann/json.hpp>

#include "roadmap/api/request.h"
#include "roadmap/api/scene_store.h"

namespace roadmap {

bool isSensorScene(const nlohmann::json& body);

// The body's cloud in the base frame, its points counted within limits.max_points after filtering; its
// `fields` point into `body`. `raw`: the data, when it came as the raw body (the JSON then holds none);
// nullptr: the base64 "data" in the JSON. `*digest_input`: the metadata without "data", then the data.
DecodedCloud sensorCloud(const nlohmann::json& body, const std::string* raw, const SceneLimits& limits,
                         std::string* digest_input);

}  // namespace roadmap
