// A scene from a file, as the body of PUT /v1/scenes/{name} ({"obstacles": [...]}), chosen by the file's
// extension: ".json" is that body itself. Point-cloud and depth-image formats join the table in
// scene_file.cpp as their decoders are written (each turns its file into the same body).
#pragma once

#include <string>

#include <nlohmann/json.hpp>

namespace roadmap::bench {

// Throws std::invalid_argument naming the file and what is wrong (unreadable, unknown extension, no
// "obstacles" array).
nlohmann::json loadSceneFile(const std::string& path);

}  // namespace roadmap::bench
