"""Scenes from sensors over HTTP (docs/http.md "Scenes from sensors"): depth images and PCD files, as base64
in JSON or as the raw body, become the cloud a JSON scene of their points makes."""
import array
import json
import os
import random
import struct
import sys
import threading
import unittest

import harness as h
import sensor_files as sf
from harness import validate

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
FIXTURES = os.path.join(ROOT, "tests", "fixtures", "sensors")
sys.path.insert(0, os.path.join(ROOT, "clients", "python", "src"))
import roadmap_client as rc  # noqa: E402

IDENTITY = [1.0, 0.0, 0.0, 0.0]
W, H = 16, 12
CAMERA = {"fx": 40.0, "fy": 42.0, "cx": 7.5, "cy": 5.25}
POSITION = [0.1, -0.1, 0.0]  # looking along the base's +z: the patch lies near (0.1, -0.1, 0.2)


def patch_units(depth_mm=200, holes=True):
    """A wall at about depth_mm millimetres, a few pixels without a return (0)."""
    return [0 if holes and (u * 7 + v * 3) % 11 == 0 else depth_mm + (u + 2 * v) % 9 for v in range(H) for u in range(W)]


def depth_meta(units=None, orientation=IDENTITY, position=POSITION, **extra):
    meta = dict(CAMERA, width=W, height=H, encoding="uint16", depth_scale=0.001,
                pose={"position": position, "orientation": orientation})
    meta.update(extra)
    return meta


def u16(units):
    return struct.pack("<%dH" % len(units), *units)


class SensorScenesTest(h.ServerTestCase):
    SCRATCH = "sensor-scenes"

    @classmethod
    def server_args(cls):
        return ("--max-scene-points", "20000", "--max-depth-pixels", "100000", "--max-scene-body", "4000000")

    @classmethod
    def setUpClass(cls):
        super().setUpClass()
        cls.client = rc.RoadmapClient(cls.url)

    def put_json(self, name, body, check=True):
        if check:
            validate(body, "scene_request.json")
        return h.request_json(self.port, "PUT", "/v1/scenes/" + name, body)

    def put_raw(self, name, meta, data, content_type="application/octet-stream"):
        return h.request_json(self.port, "PUT", "/v1/scenes/" + name, data, content_type=content_type,
                              extra_headers={"Scene-Source": json.dumps(meta)})

    def put_depth(self, name, units, radius=0.01, raw=False, check=True, **meta):
        m = depth_meta(**meta)
        if raw:
            return self.put_raw(name, {"depth_image": m, "radius": radius}, u16(units))
        return self.put_json(name, {"depth_image": dict(m, data=sf.b64(u16(units))), "radius": radius}, check)

    def sample(self, name, n=100000):
        status, _, got = h.request_json(self.port, "GET", "/v1/scenes/%s?points=%d" % (name, n))
        self.assertEqual(status, 200, got)
        return got

    def plans(self, scene_or_obstacles, pairs):
        out = []
        for start, goal in pairs:
            body = {"start": {"id": start}, "goal": {"id": goal}, "options": {"refine": "none"}}
            body.update({"scene": scene_or_obstacles} if isinstance(scene_or_obstacles, str)
                        else {"obstacles": scene_or_obstacles})
            status, _, answer = h.request_json(self.port, "POST", "/v1/plan", body)
            a = h.without_times(answer)
            a.pop("scene", None)
            out.append((status, a))
        return out

    def pairs(self, seed, k=12):
        rng = random.Random(seed)
        return [(rng.randrange(self.n), rng.randrange(self.n)) for _ in range(k)]

    def test_a_depth_image_is_the_cloud_of_its_pinhole_projection_in_either_transport(self):
        units = patch_units()
        s1, _, by_json = self.put_depth("wall-json", units)
        s2, _, by_raw = self.put_depth("wall-raw", units, raw=True)
        self.assertEqual((s1, s2), (201, 201), (by_json, by_raw))
        validate(by_json, "scene_response.json")
        want = sf.project_identity(units, W, H, CAMERA["fx"], CAMERA["fy"], CAMERA["cx"], CAMERA["cy"], 0.001, POSITION)
        self.assertEqual(by_json["points"], len(want))
        self.assertLess(len(want), W * H)  # the holes are no returns
        self.assertEqual(by_json["digest"], by_raw["digest"])
        for name in ("wall-json", "wall-raw"):
            got = self.sample(name)
            validate(got, "scene_response.json")
            self.assertEqual(got["sample"], want)
        few = self.sample("wall-json", 10)["sample"]
        self.assertEqual(few, [want[k * len(want) // 10] for k in range(10)])

    def test_a_depth_image_and_the_json_cloud_it_projects_to_plan_identically(self):
        units = patch_units()
        self.assertEqual(self.put_depth("wall", units)[0], 201)
        want = sf.project_identity(units, W, H, CAMERA["fx"], CAMERA["fy"], CAMERA["cx"], CAMERA["cy"], 0.001, POSITION)
        cloud = [{"type": "points", "points": want, "radius": 0.01}]
        self.assertEqual(self.put_json("wall-cloud", {"obstacles": cloud})[0], 201)
        # A turned camera: the JSON cloud is the points the server answers for the image.
        turned = [0.5, 0.5, -0.5, 0.5]
        self.assertEqual(self.put_depth("turned", units, orientation=turned, position=[0.3, -0.1, 0.2])[0], 201)
        turned_points = self.sample("turned")["sample"]
        self.assertEqual(self.put_json("turned-cloud", {"obstacles": [
            {"type": "points", "points": turned_points, "radius": 0.01}]})[0], 201)
        pairs = self.pairs(11)
        bare = self.plans([], pairs)
        for image, as_json in (("wall", "wall-cloud"), ("turned", "turned-cloud")):
            a, b = self.plans(image, pairs), self.plans(as_json, pairs)
            self.assertEqual(a, b, image)
            self.assertEqual(a, self.plans(cloud if image == "wall" else as_json, pairs))
        self.assertNotEqual(self.plans("wall", pairs), bare, "the wall changed no plan: this test would not see it")

    def test_voxel_size_downsamples_a_depth_image_as_it_does_a_json_cloud(self):
        units = patch_units()
        want = sf.project_identity(units, W, H, CAMERA["fx"], CAMERA["fy"], CAMERA["cx"], CAMERA["cy"], 0.001, POSITION)
        body = depth_meta()
        self.put_json("voxel-image", {"depth_image": dict(body, data=sf.b64(u16(units))), "radius": 0.01,
                                      "voxel_size": 0.01})
        self.put_json("voxel-cloud", {"obstacles": [{"type": "points", "points": want, "radius": 0.01,
                                                     "voxel_size": 0.01}]})
        a, b = self.sample("voxel-image"), self.sample("voxel-cloud")
        self.assertEqual(a["sample"], b["sample"])
        self.assertLess(a["points"], len(want))

    def test_a_pcd_file_in_each_data_kind_gives_its_finite_points_through_the_pose(self):
        rng = random.Random(4)
        pts = [[sf.f32(rng.uniform(-0.05, 0.05)), sf.f32(rng.uniform(-0.05, 0.05)), sf.f32(rng.uniform(0.1, 0.2))]
               for _ in range(300)]
        pts[7][1] = float("nan")
        pts[100] = [float("nan")] * 3
        finite = [p for p in pts if all(v == v for v in p)]
        position = [0.05, -0.02, 0.03]
        want = [[p[0] + position[0], p[1] + position[1], p[2] + position[2]] for p in finite]
        for kind in ("ascii", "binary", "binary_compressed"):
            data = sf.write_pcd(pts, kind)
            self.assertEqual(sf.read_pcd(data), finite)
            pose = {"position": position, "orientation": IDENTITY}
            s1, _, a = self.put_json("pcd-" + kind, {"pcd": {"data": sf.b64(data), "pose": pose}, "radius": 0.01})
            s2, _, b = self.put_raw("pcd-raw-" + kind, {"pcd": {"pose": pose}, "radius": 0.01}, data)
            self.assertEqual((s1, s2), (201, 201), (a, b))
            self.assertEqual((a["points"], a["digest"]), (len(finite), b["digest"]))
            self.assertEqual(self.sample("pcd-" + kind)["sample"], want, kind)

    def test_real_pcl_files_give_the_points_an_independent_reader_finds(self):
        for name in ("milk.pcd", "bun0.pcd"):
            with open(os.path.join(FIXTURES, name), "rb") as f:
                data = f.read()
            want = []
            seen = set()
            for p in sf.read_pcd(data):
                if tuple(p) not in seen:
                    seen.add(tuple(p))
                    want.append(p)
            info = self.client.put_pcd_scene("real-" + name[:-4], os.path.join(FIXTURES, name),
                                             {"position": [0, 0, 0], "orientation": IDENTITY}, radius=0.005)
            self.assertEqual(info.points, len(want), name)
            self.assertEqual(self.sample("real-" + name[:-4])["sample"], want, name)

    def test_a_real_kinect_frame_projects_to_the_cloud_pcl_made_of_it(self):
        with open(os.path.join(FIXTURES, "kinect_depth_160x120.u16"), "rb") as f:
            data = f.read()
        with open(os.path.join(FIXTURES, "kinect_crop_pcl_points.json")) as f:
            pcl = json.load(f)
        u0, v0, w, h_ = pcl["crop"]
        depth = array.array("H")
        depth.frombytes(data)
        if sys.byteorder == "big":
            depth.byteswap()
        info = self.client.put_depth_scene("kinect", depth, {"fx": 525.0, "fy": 525.0, "cx": 320.0 - u0,
                                                            "cy": 240.0 - v0, "width": w, "height": h_},
                                           {"position": [0, 0, 0], "orientation": IDENTITY}, depth_scale=0.001,
                                           radius=0.005, stride=pcl["stride"])
        want = [p for p in pcl["points"] if p is not None]
        self.assertEqual(info.points, len(want))
        got = self.sample("kinect")["sample"]
        self.assertEqual(len(got), len(want))
        worst = max(abs(a - b) for p, q in zip(got, want) for a, b in zip(p, q))
        self.assertLess(worst, 1e-6)  # PCL's are float32

    def test_the_python_client_sends_numpy_free_depth_as_rows_arrays_and_bytes(self):
        units = patch_units()
        rows = [units[v * W:(v + 1) * W] for v in range(H)]
        pose = {"position": POSITION, "orientation": IDENTITY}
        by_rows = self.client.put_depth_scene("client-rows", rows, CAMERA, pose, radius=0.01)
        flat = dict(CAMERA, width=W, height=H)
        by_bytes = self.client.put_depth_scene("client-bytes", u16(units), flat, pose, radius=0.01)
        metres = array.array("f", [u * 0.001 for u in units])
        by_floats = self.client.put_depth_scene("client-floats", metres, flat, pose, radius=0.01, max_depth=0.205)
        want = sf.project_identity(units, W, H, CAMERA["fx"], CAMERA["fy"], CAMERA["cx"], CAMERA["cy"], 0.001, POSITION)
        self.assertEqual((by_rows.points, by_bytes.points, by_rows.digest), (len(want), len(want), by_bytes.digest))
        near = [z for z in (sf.f32(u * 0.001) for u in units) if 0 < z <= 0.205]
        self.assertEqual(by_floats.points, len(near))
        self.assertEqual(self.client.scene_points("client-rows", 5), [want[k * len(want) // 5] for k in range(5)])
        with self.assertRaises(rc.InvalidRequest):
            self.client.put_depth_scene("client-rows", rows, CAMERA, pose)  # no radius

    def test_a_plan_during_replacements_uses_one_whole_version(self):
        near, far = patch_units(200), patch_units(1800, holes=False)
        pairs = self.pairs(23, 6)
        expected = {}
        for units in (near, far):
            status, _, put = self.put_depth("swap", units)
            self.assertIn(status, (200, 201), put)
            expected[put["digest"]] = self.plans("swap", pairs)
        self.assertEqual(len(expected), 2)
        self.assertNotEqual(*expected.values(), "the two versions plan alike: this test would not see a mix")
        stop = threading.Event()
        failures = []

        def replace():
            k = 0
            while not stop.is_set():
                status, _, put = self.put_depth("swap", near if k % 2 else far, raw=k % 3 == 0)
                if status != 200:
                    failures.append(put)
                k += 1

        t = threading.Thread(target=replace)
        t.start()
        try:
            for _ in range(4):
                for i, (start, goal) in enumerate(pairs):
                    body = {"start": {"id": start}, "goal": {"id": goal}, "options": {"refine": "none"},
                            "scene": "swap"}
                    status, _, answer = h.request_json(self.port, "POST", "/v1/plan", body)
                    digest = answer["scene"]["digest"]
                    a = h.without_times(answer)
                    a.pop("scene")
                    self.assertEqual((status, a), expected[digest][i])
        finally:
            stop.set()
            t.join()
        self.assertEqual(failures, [])

    def assert_refused(self, put, status, code, names):
        got_status, _, body = put()
        self.assertEqual((got_status, body["error"]["code"]), (status, code), body)
        self.assertIn(names, body["error"]["message"])

    def test_bad_sensor_data_is_refused_naming_the_field_and_the_old_version_keeps_serving(self):
        units = patch_units()
        status, _, old = self.put_depth("keep", units)
        self.assertEqual(status, 201)
        pose = {"position": [0, 0, 0], "orientation": IDENTITY}
        pts = [[0.01 * k, 0.0, 0.2] for k in range(20)]
        binary = sf.write_pcd(pts, "binary")
        compressed = sf.write_pcd(pts, "binary_compressed")
        block = compressed.index(b"DATA binary_compressed\n") + 23 + 8
        corrupt = compressed[:block] + bytes([0x3f]) + compressed[block + 1:]
        big = [1000] * (400 * 300)

        def pcd(data, raw=False):
            if raw:
                return lambda: self.put_raw("keep", {"pcd": {"pose": pose}, "radius": 0.01}, data)
            return lambda: self.put_json("keep", {"pcd": {"data": sf.b64(data), "pose": pose}, "radius": 0.01}, False)

        cases = [
            (lambda: self.put_depth("keep", units[:-1], check=False), 400, "invalid_field", "depth_image.data"),
            (lambda: self.put_depth("keep", units, check=False, raw=True, encoding="float32", depth_scale=None), 400,
             "invalid_field", "depth_image.depth_scale"),
            (lambda: self.put_depth("keep", units, check=False, raw=True, encoding="float32"), 400, "invalid_field", "depth_image"),
            (lambda: self.put_depth("keep", units, check=False, fx=0.0), 400, "invalid_field", "depth_image.fx"),
            (lambda: self.put_depth("keep", units, check=False, fy=-42.0), 400, "invalid_field", "depth_image.fy"),
            (lambda: h.request_json(self.port, "PUT", "/v1/scenes/keep", json.dumps(
                {"depth_image": dict(depth_meta(), data=sf.b64(u16(units))), "radius": 0.01}).replace(
                    '"fx": 40.0', '"fx": 1e400').encode()), 400, "malformed_json", ""),  # no infinity in JSON
            (lambda: self.put_depth("keep", units, check=False, orientation=[1.0, 0.0, 0.0, 0.01]), 400, "invalid_field",
             "depth_image.pose.orientation"),
            (lambda: self.put_depth("keep", units, check=False, stride=0), 400, "invalid_field", "depth_image.stride"),
            (lambda: self.put_depth("keep", big, raw=True, width=400, height=300), 413, "scene_too_large",
             "depth_image.width"),
            (lambda: self.put_depth("keep", [1000] * (200 * 101), raw=True, width=200, height=101), 413,
             "scene_too_large", "depth_image.points"),
            (lambda: self.put_json("keep", {"depth_image": dict(depth_meta(), data="!!!!"), "radius": 0.01}, False), 400,
             "invalid_field", "depth_image.data"),
            (pcd(binary.replace(b"FIELDS x rgb y z", b"FIELDS a rgb y z")), 400, "invalid_field", "pcd.FIELDS"),
            (pcd(binary.replace(b"POINTS 20", b"POINTS 19")), 400, "invalid_field", "pcd.POINTS"),
            (pcd(binary[:-5], raw=True), 400, "invalid_field", "pcd.data"),
            (pcd(compressed[:-3]), 400, "invalid_field", "pcd.data"),
            (pcd(corrupt, raw=True), 400, "invalid_field", "pcd.data"),
            (pcd(binary.replace(b"DATA binary", b"DATA binaryx")), 400, "invalid_field", "pcd.DATA"),
            (lambda: self.put_raw("keep", {"pcd": {"pose": pose, "data": "AAAA"}, "radius": 0.01}, binary), 400,
             "unknown_field", "pcd.data"),
            (lambda: self.put_raw("keep", {"obstacles": []}, binary), 400, "missing_field", "Scene-Source"),
            (lambda: h.request_json(self.port, "PUT", "/v1/scenes/keep", binary, content_type="application/octet-stream"),
             400, "invalid_header", "Scene-Source"),
            (lambda: h.request_json(self.port, "POST", "/v1/plan", binary, content_type="application/octet-stream"),
             415, "unsupported_media_type", "application/json"),
            (lambda: self.put_json("keep", {"depth_image": dict(depth_meta(), data=sf.b64(u16(units))),
                                            "pcd": {"data": "", "pose": pose}, "radius": 0.01}, False), 400,
             "invalid_field", "depth_image or pcd"),
        ]
        for put, status, code, names in cases:
            with self.subTest(names=names, status=status):
                self.assert_refused(put, status, code, names)
                _, _, now = h.request_json(self.port, "GET", "/v1/scenes/keep")
                self.assertEqual((now["version"], now["digest"], now["points"]),
                                 (old["version"], old["digest"], old["points"]))
        body = {"start": {"id": 0}, "goal": {"id": 1}, "scene": "keep"}
        status, _, answer = h.request_json(self.port, "POST", "/v1/plan", body)
        self.assertEqual((status, answer["scene"]["version"]), (200, old["version"]))

    def test_the_sample_is_bounded_and_checked(self):
        self.put_depth("bounded", patch_units())
        self.assertEqual(h.request_json(self.port, "GET", "/v1/scenes/bounded?points=100001")[0], 400)
        self.assertEqual(h.request_json(self.port, "GET", "/v1/scenes/bounded?points=-1")[0], 400)
        self.assertNotIn("sample", h.request_json(self.port, "GET", "/v1/scenes/bounded")[2])
        self.assertEqual(self.sample("bounded", 0).get("sample"), None)


if __name__ == "__main__":
    unittest.main()
