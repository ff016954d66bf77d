// The 3D scene: arm, obstacles, cube path, tip paths, goal; picking a goal on a plane and dragging obstacles.
// World frame of the robot: z up, base at the origin.
import * as THREE from "three";
import { OrbitControls } from "three/addons/controls/OrbitControls.js";
import { armShape, robotSections } from "./kinematics.js";

export const COLORS = {
  background: 0x11151c,
  arm: [0xff8a1c, 0xffa43d, 0xffbe5c, 0xff9730, 0xffb14c],  // sections 1..5, one orange hue, neighbours apart
  roadmapPath: 0x1ec8ff,
  ikPath: 0xb27cff,
  cubes: 0x1ec8ff,
  obstacle: { sphere: 0xe5484d, box: 0xe040c0, capsule: 0xe8e030, points: 0x6cb80c },  // red, magenta, yellow, lime
  goal: 0x3ddc84,
  scenePoints: 0x4fd1c5,  // teal: a named scene's points, drawn but not the page's own obstacles
  tipDirection: 0xfff36b,
  start: 0xf2f2f2,
};

const TUBE_SEGMENTS = 16;
// The view is framed for an arm of this reach (the default's three 15 cm sections); a longer arm is seen from
// proportionally farther, over a floor grid as large as its reach, so that all of its workspace is in view.
const FRAMED_REACH = 0.45;
const CAMERA = [0.62, -0.78, 0.42], TARGET = [0.02, 0.04, 0.1];

export class Scene3D {
  constructor(container) {
    this.container = container;
    this.renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
    this.renderer.setPixelRatio(window.devicePixelRatio);
    container.appendChild(this.renderer.domElement);
    this.scene = new THREE.Scene();
    this.scene.background = new THREE.Color(COLORS.background);
    this.camera = new THREE.PerspectiveCamera(40, 1, 0.005, 20);
    this.camera.up.set(0, 0, 1);
    this.camera.position.set(...CAMERA);
    this.controls = new OrbitControls(this.camera, this.renderer.domElement);
    this.controls.target.set(...TARGET);
    this.controls.update();
    this.viewScale = 1;
    this.controls.addEventListener("change", () => this.requestRender());
    this.addLightsAndFloor();
    this.groups = {};
    for (const name of ["arm", "obstacles", "scenePoints", "cubes", "paths", "goal", "goalDirection", "start", "pickPlane"]) {
      this.groups[name] = new THREE.Group();
      this.scene.add(this.groups[name]);
    }
    this.robot = null;
    this.obstacleMeshes = [];
    this.onGoalPicked = null;     // (point) => void
    this.onObstacleMoved = null;    // (index, center) => void
    this.onObstacleSelected = null; // (index) => void
    this.pickingGoal = false;
    this.installPointer();
    new ResizeObserver(() => this.resize()).observe(container);
    this.resize();
  }

  // Renders once at the next animation frame; the scene is drawn only when something changed (software
  // WebGL on a busy machine has no frames to spare).
  requestRender() {
    if (this.renderPending) return;
    this.renderPending = true;
    requestAnimationFrame(() => {
      this.renderPending = false;
      this.renderer.render(this.scene, this.camera);
    });
  }

  addLightsAndFloor() {
    this.scene.add(new THREE.HemisphereLight(0xdde8ff, 0x202020, 1.6));
    const sun = new THREE.DirectionalLight(0xffffff, 2.2);
    sun.position.set(1, -1.5, 2);
    this.scene.add(sun);
    this.setFloor(1);
    const base = new THREE.Mesh(new THREE.CylinderGeometry(0.045, 0.045, 0.012, 32),
                                new THREE.MeshStandardMaterial({ color: 0x6b7380, metalness: 0.3, roughness: 0.6 }));
    base.rotation.x = Math.PI / 2;
    base.position.z = -0.006;
    this.scene.add(base);
    const axes = new THREE.AxesHelper(0.08);
    axes.position.z = 0.001;
    this.scene.add(axes);
  }

  resize() {
    const w = this.container.clientWidth || 1, h = this.container.clientHeight || 1;
    this.renderer.setSize(w, h, false);
    this.camera.aspect = w / h;
    this.camera.updateProjectionMatrix();
    this.requestRender();
  }

  // A grid of 5 cm squares over a square of `size` metres, in the xy plane.
  setFloor(size) {
    if (this.floor) {
      this.scene.remove(this.floor);
      this.floor.geometry.dispose();
      this.floor.material.dispose();
    }
    this.floorSize = size;
    this.floor = new THREE.GridHelper(size, Math.round(size / 0.05), 0x3a4556, 0x232b36);
    this.floor.rotation.x = Math.PI / 2;  // into the xy plane
    this.scene.add(this.floor);
  }

  // robot: either form of the server's robot, or robotSections' array; the view is framed for its reach.
  setRobot(robot) {
    this.robot = robotSections(robot);
    const reach = this.robot.reduce((s, sec) => s + sec.L + sec.sigma, 0);
    const scale = Math.max(1, reach / FRAMED_REACH);
    if (scale !== this.viewScale) {
      this.viewScale = scale;
      this.camera.position.set(...CAMERA.map((x) => x * scale));
      this.controls.target.set(...TARGET.map((x) => x * scale));
      this.controls.update();
    }
    const floor = Math.max(1, Math.ceil(20 * reach) / 10);
    if (floor !== this.floorSize) this.setFloor(floor);
    this.requestRender();
  }

  // Empties a group (every setter starts here) and schedules a render.
  clear(group) {
    this.requestRender();
    for (const child of [...group.children]) {
      group.remove(child);
      child.traverse((o) => {
        if (o.geometry) o.geometry.dispose();
        if (o.material) o.material.dispose();
      });
    }
  }

  // The arm in configuration `lengths`, its sections as tubes of `radius`.
  setArm(lengths, radius) {
    const g = this.groups.arm;
    this.clear(g);
    if (!lengths || !this.robot) return;
    const shape = armShape(lengths, this.robot, TUBE_SEGMENTS);
    const r = Math.max(radius, 0.003);
    shape.sections.forEach((pts, i) => {
      const curve = new THREE.CatmullRomCurve3(pts.map((p) => new THREE.Vector3(...p)));
      const mat = new THREE.MeshStandardMaterial({ color: COLORS.arm[i % COLORS.arm.length], roughness: 0.45, metalness: 0.05 });
      g.add(new THREE.Mesh(new THREE.TubeGeometry(curve, TUBE_SEGMENTS, r, 16, false), mat));
      const cap = new THREE.Mesh(new THREE.SphereGeometry(r * 1.08, 16, 12), mat.clone());
      cap.position.set(...pts[pts.length - 1]);
      g.add(cap);
    });
    for (const [a, b] of shape.joints) g.add(tube([a, b], r * 0.8, 0x9aa3b0, false));
    if (this.showTipDirection) {  // where the tip points, along the motion
      const arrow = new THREE.ArrowHelper(new THREE.Vector3(...shape.tangent), new THREE.Vector3(...shape.tip), 0.07,
                                          COLORS.tipDirection, 0.018, 0.01);
      g.add(arrow);
    }
    return shape.tip;
  }

  // obstacles: API obstacle objects, each drawn as the server sees it; every one can be dragged.
  setObstacles(obstacles, selected) {
    const g = this.groups.obstacles;
    this.clear(g);
    this.obstacleMeshes = [];
    obstacles.forEach((o, i) => {
      const object = obstacleObject(o, i === selected);
      if (!object) return;
      object.traverse((m) => {
        m.userData.index = i;
        if (m.isMesh) this.obstacleMeshes.push(m);
      });
      object.userData.center = obstacleCenter(o);
      g.add(object);
    });
  }

  // points: [[x, y, z], ...] of a named scene, drawn as dots (they are not dragged or sent with plans).
  setScenePoints(points) {
    const g = this.groups.scenePoints;
    this.clear(g);
    if (!points || !points.length) return this.requestRender();
    const geo = new THREE.BufferGeometry();
    geo.setAttribute("position", new THREE.Float32BufferAttribute(points.flat(), 3));
    g.add(new THREE.Points(geo, new THREE.PointsMaterial({ color: COLORS.scenePoints, size: 0.005 })));
    this.requestRender();
  }

  setCubes(cubes, size) {
    const g = this.groups.cubes;
    this.clear(g);
    if (!cubes || !cubes.length) return;
    const box = new THREE.EdgesGeometry(new THREE.BoxGeometry(size, size, size));
    const mat = new THREE.LineBasicMaterial({ color: COLORS.cubes, transparent: true, opacity: 0.28 });
    for (const c of cubes) {
      const e = new THREE.LineSegments(box, mat);
      e.position.set((c[0] + 0.5) * size, (c[1] + 0.5) * size, (c[2] + 0.5) * size);
      g.add(e);
    }
  }

  // paths: [{points: [[x,y,z]...], color}] drawn as thin unlit tubes.
  setPaths(paths) {
    const g = this.groups.paths;
    this.clear(g);
    for (const p of paths) if (p.points.length >= 2) g.add(tube(p.points, p.radius || 0.0022, p.color, true));
  }

  // The group's content replaced by a sphere of this radius and colour at point; false (the group empty) without one.
  setMarker(g, point, radius, segments, color) {
    this.clear(g);
    if (!point) return false;
    const m = new THREE.Mesh(new THREE.SphereGeometry(radius, ...segments), new THREE.MeshBasicMaterial({ color }));
    m.position.set(...point);
    g.add(m);
    return true;
  }

  setGoal(point, cubeSize) {
    const g = this.groups.goal;
    if (!this.setMarker(g, point, 0.009, [20, 14], COLORS.goal)) return;
    if (cubeSize) {
      const c = point.map((x) => (Math.floor(x / cubeSize) + 0.5) * cubeSize);
      const box = new THREE.LineSegments(new THREE.EdgesGeometry(new THREE.BoxGeometry(cubeSize, cubeSize, cubeSize)),
                                         new THREE.LineBasicMaterial({ color: COLORS.goal }));
      box.position.set(...c);
      g.add(box);
    }
  }

  // The asked direction as a cone at the goal: apex at the goal, axis along the direction, half-angle the
  // tolerance (drawn at most 85 degrees wide); null: none. The arm then also shows its tip direction.
  setGoalDirection(point, direction) {
    const g = this.groups.goalDirection;
    this.clear(g);
    this.showTipDirection = !!direction;
    if (!point || !direction) {
      this.requestRender();
      return;
    }
    const h = 0.06, half = Math.min(direction.tolerance_deg, 85) * Math.PI / 180;
    const geometry = new THREE.ConeGeometry(h * Math.tan(half), h, 32, 1, true);
    geometry.translate(0, -h / 2, 0);  // apex at the origin, opening towards -y
    const cone = new THREE.Mesh(geometry, new THREE.MeshBasicMaterial({
      color: COLORS.goal, transparent: true, opacity: 0.25, side: THREE.DoubleSide, depthWrite: false }));
    const axis = new THREE.Vector3(...direction.direction).normalize();
    cone.quaternion.setFromUnitVectors(new THREE.Vector3(0, -1, 0), axis);
    cone.position.set(...point);
    cone.name = "goal-direction-cone";
    g.add(cone);
    g.add(new THREE.ArrowHelper(axis, new THREE.Vector3(...point), h * 1.4, COLORS.goal, 0.016, 0.009));
    this.requestRender();
  }

  setStartTip(point) {
    this.setMarker(this.groups.start, point, 0.007, [16, 12], COLORS.start);
  }

  // While picking, a translucent plane at height z takes clicks as goal points.
  setPickingGoal(on, z) {
    this.pickingGoal = on;
    this.pickZ = z;
    const g = this.groups.pickPlane;
    this.clear(g);
    if (!on) return;
    const plane = new THREE.Mesh(new THREE.PlaneGeometry(this.floorSize, this.floorSize),
      new THREE.MeshBasicMaterial({ color: COLORS.goal, transparent: true, opacity: 0.12, side: THREE.DoubleSide,
                                    depthWrite: false }));
    plane.position.z = z;
    g.add(plane);
    g.add(new THREE.LineSegments(new THREE.EdgesGeometry(plane.geometry), new THREE.LineBasicMaterial({ color: COLORS.goal })));
    g.children[1].position.z = z;
  }

  // Client (CSS pixel) coordinates of a world point, for tests that drive the pointer.
  screenPosition(point) {
    const v = new THREE.Vector3(...point).project(this.camera);
    const rect = this.renderer.domElement.getBoundingClientRect();
    return { x: rect.left + ((v.x + 1) / 2) * rect.width, y: rect.top + ((1 - v.y) / 2) * rect.height };
  }

  ray(event) {
    const rect = this.renderer.domElement.getBoundingClientRect();
    const ndc = new THREE.Vector2(((event.clientX - rect.left) / rect.width) * 2 - 1,
                                  -((event.clientY - rect.top) / rect.height) * 2 + 1);
    const caster = new THREE.Raycaster();
    caster.setFromCamera(ndc, this.camera);
    return caster;
  }

  installPointer() {
    const el = this.renderer.domElement;
    let drag = null, down = null;
    el.addEventListener("pointerdown", (ev) => {
      down = { x: ev.clientX, y: ev.clientY };
      const caster = this.ray(ev);
      const hit = caster.intersectObjects(this.obstacleMeshes, false)[0];
      if (!hit) return;
      const index = hit.object.userData.index;
      const center = new THREE.Vector3(...this.groups.obstacles.children.find((c) => c.userData.index === index)
        .userData.center);
      const normal = this.camera.getWorldDirection(new THREE.Vector3());
      drag = { index, plane: new THREE.Plane().setFromNormalAndCoplanarPoint(normal, center),
               offset: hit.point.clone().sub(center) };
      this.controls.enabled = false;
      el.setPointerCapture(ev.pointerId);
      if (this.onObstacleSelected) this.onObstacleSelected(index);
    });
    el.addEventListener("pointermove", (ev) => {
      if (!drag) return;
      const p = this.ray(ev).ray.intersectPlane(drag.plane, new THREE.Vector3());
      if (p && this.onObstacleMoved) this.onObstacleMoved(drag.index, p.sub(drag.offset).toArray());
    });
    el.addEventListener("pointerup", (ev) => {
      const moved = down && Math.hypot(ev.clientX - down.x, ev.clientY - down.y) > 4;
      if (drag) {
        drag = null;
        this.controls.enabled = true;
      } else if (this.pickingGoal && !moved) {
        const plane = new THREE.Plane(new THREE.Vector3(0, 0, 1), -this.pickZ);
        const p = this.ray(ev).ray.intersectPlane(plane, new THREE.Vector3());
        if (p && this.onGoalPicked) this.onGoalPicked(p.toArray());
      }
      down = null;
    });
  }
}

function tube(points, radius, color, unlit) {
  const curve = new THREE.CurvePath();
  const v = points.map((p) => new THREE.Vector3(...p));
  for (let i = 1; i < v.length; i++) curve.add(new THREE.LineCurve3(v[i - 1], v[i]));
  const mat = unlit ? new THREE.MeshBasicMaterial({ color }) : new THREE.MeshStandardMaterial({ color });
  return new THREE.Mesh(new THREE.TubeGeometry(curve, Math.max(2 * (v.length - 1), 2), radius, 8, false), mat);
}

function obstacleMaterial(type, selected) {
  // Some of its own colour as emission keeps each kind's hue readable under the bluish sky light; the
  // selected one glows more (whitening it would wash out its hue). Cloud balls are opaque (hundreds of
  // overlapping translucent ones wash out) and darker (fully lit, the full colour would clip to pale).
  const solid = type === "points";
  const color = new THREE.Color(COLORS.obstacle[type]).multiplyScalar(solid ? 0.6 : 1);
  const glow = (solid ? 0.1 : 0.25) + (selected ? 0.5 : 0);
  return new THREE.MeshStandardMaterial({ color, emissive: color, emissiveIntensity: glow, transparent: !solid,
                                          opacity: solid ? 1 : 0.6, roughness: 0.5, depthWrite: solid });
}

// The point a drag moves: a sphere's or box's centre, a capsule's midpoint, a cloud's centroid.
function obstacleCenter(o) {
  if (o.type === "capsule") return o.a.map((x, k) => (x + o.b[k]) / 2);
  if (o.type === "points") {
    const n = Math.max(o.points.length, 1);
    return [0, 1, 2].map((k) => o.points.reduce((s, p) => s + p[k], 0) / n);
  }
  return o.center;
}

// The four kinds of the API (docs/http.md); null for one this page does not know or an empty cloud.
function obstacleObject(o, selected) {
  const mat = obstacleMaterial(o.type, selected);
  if (o.type === "sphere") {
    const m = new THREE.Mesh(new THREE.SphereGeometry(o.radius, 32, 20), mat);
    m.position.set(...o.center);
    return m;
  }
  if (o.type === "box") {
    const h = o.half_extents;
    const m = new THREE.Mesh(new THREE.BoxGeometry(2 * h[0], 2 * h[1], 2 * h[2]), mat);
    m.position.set(...o.center);
    const q = o.rotation || [1, 0, 0, 0];  // [w, x, y, z]; three.js takes (x, y, z, w)
    m.quaternion.set(q[1], q[2], q[3], q[0]).normalize();
    return m;
  }
  if (o.type === "capsule") {
    const a = new THREE.Vector3(...o.a), b = new THREE.Vector3(...o.b);
    const axis = b.clone().sub(a);
    const m = new THREE.Mesh(new THREE.CapsuleGeometry(o.radius, axis.length(), 8, 24), mat);
    m.position.copy(a).add(b).multiplyScalar(0.5);
    if (axis.length() > 0) m.quaternion.setFromUnitVectors(new THREE.Vector3(0, 1, 0), axis.normalize());
    return m;
  }
  if (o.type === "points" && o.points.length) {
    const geo = new THREE.SphereGeometry(Math.max(o.radius, 0.001), 10, 8);
    const m = new THREE.InstancedMesh(geo, mat, o.points.length);
    const at = new THREE.Matrix4();
    o.points.forEach((p, i) => m.setMatrixAt(i, at.makeTranslation(p[0], p[1], p[2])));
    m.computeBoundingSphere();
    return m;
  }
  return null;
}
