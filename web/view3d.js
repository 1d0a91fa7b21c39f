// The 3D view (three.js): the table and workspace, the objects as their categories' shapes in
// their colours, the UR5e as the robot model's link capsules (their poses come from the server),
// the suction cup and its state, the goal as translucent ghosts, the safety box and the overhead
// camera's frustum. Orbit, pan, zoom, reset; a click on an object selects it. World frame, z up.
// main.js imports this module (and with it three.js) only when the view first opens.

import * as THREE from 'three';
import { OrbitControls } from 'three/addons/OrbitControls.js';
import { colorOf } from './colors.js';
import { capsuleTransform, frustumCorners } from './execution.js';

const ARM_COLOR = 0xc9ced6;
const JOINT_COLOR = 0x3c8dbc;
const CUP_OFF = 0x555a63;
const CUP_ON = 0x3ddc84;
const HOME_EYE = [1.3, 0.72, 0.68];
const HOME_TARGET = [0.45, 0, 0.12];

/** A unit-sized geometry for a category (fits a 1 × 1 × 1 box centred at the origin, z up). */
function unitGeometry(category) {
  const c = String(category).toLowerCase().replace(/s$/, '');
  const upright = (g) => g.rotateX(Math.PI / 2);
  if (['cylinder', 'can', 'cup', 'puck', 'disc', 'disk'].includes(c)) return upright(new THREE.CylinderGeometry(0.5, 0.5, 1, 32));
  if (c === 'plate') return upright(new THREE.CylinderGeometry(0.5, 0.45, 1, 32));
  if (c === 'bowl') {
    const profile = [[0.28, -0.5], [0.5, 0.5], [0.44, 0.5], [0.24, -0.38], [0, -0.38]].map(([r, y]) => new THREE.Vector2(r, y));
    return upright(new THREE.LatheGeometry(profile, 32));
  }
  if (c === 'ring') return new THREE.TorusGeometry(0.4, 0.1, 12, 32).scale(1, 1, 5);
  if (c === 'cone') return upright(new THREE.ConeGeometry(0.5, 1, 32));
  if (c === 'pyramid') return upright(new THREE.ConeGeometry(Math.SQRT1_2, 1, 4).rotateY(Math.PI / 4));
  if (['ball', 'sphere'].includes(c)) return new THREE.SphereGeometry(0.5, 24, 16);
  if (c === 'tray') {
    const parts = [[0, 0, -0.45, 1, 1, 0.1], [0, 0.46, 0, 1, 0.08, 1], [0, -0.46, 0, 1, 0.08, 1], [0.46, 0, 0, 0.08, 1, 1], [-0.46, 0, 0, 0.08, 1, 1]];
    const merged = parts.map(([x, y, z, sx, sy, sz]) => new THREE.BoxGeometry(sx, sy, sz).translate(x, y, z));
    return mergeGeometries(merged);
  }
  return new THREE.BoxGeometry(1, 1, 1);
}

/** Non-indexed union of a few geometries' positions and normals (a tray's five boards). */
function mergeGeometries(geometries) {
  const positions = [];
  const normals = [];
  for (const g of geometries) {
    const flat = g.toNonIndexed();
    positions.push(...flat.attributes.position.array);
    normals.push(...flat.attributes.normal.array);
  }
  const out = new THREE.BufferGeometry();
  out.setAttribute('position', new THREE.Float32BufferAttribute(positions, 3));
  out.setAttribute('normal', new THREE.Float32BufferAttribute(normals, 3));
  return out;
}

function rgbColor(object) {
  const [r, g, b] = colorOf(object);
  return new THREE.Color(r / 255, g / 255, b / 255);
}

/** The reason a 3D view cannot be drawn here, or null when WebGL works. */
export function webglProblem(doc = document) {
  try {
    const canvas = doc.createElement('canvas');
    const gl = canvas.getContext('webgl2') ?? canvas.getContext('webgl');
    return gl ? null : 'this browser gives the page no WebGL context (hardware acceleration off, or no GPU driver)';
  } catch (err) {
    return `WebGL failed: ${err.message}`;
  }
}

export class View3d {
  /** `robot` is the welcome message's `robot`; `onSelect(id)` is told of clicked objects. */
  constructor(container, { robot, onSelect }) {
    this.container = container;
    this.onSelect = onSelect;
    this.renderer = new THREE.WebGLRenderer({ antialias: false, alpha: false, powerPreference: "high-performance" });
    this.renderer.setPixelRatio(1);
    this.renderer.setClearColor(0x151920);
    container.appendChild(this.renderer.domElement);
    this.scene = new THREE.Scene();
    this.camera = new THREE.PerspectiveCamera(45, 1, 0.01, 20);
    this.camera.up.set(0, 0, 1);
    this.controls = new OrbitControls(this.camera, this.renderer.domElement);
    this.controls.addEventListener('change', () => { this.dirty = true; });
    this.scene.add(new THREE.HemisphereLight(0xffffff, 0x303540, 1.6));
    const sun = new THREE.DirectionalLight(0xffffff, 1.6);
    sun.position.set(0.8, 0.6, 2);
    this.scene.add(sun);
    this.objects = new Map();
    this.ghosts = new THREE.Group();
    this.scene.add(this.ghosts);
    this.sceneKey = '';
    this.selected = null;
    this.live = false;
    this.paused = false;
    this.dirty = true;
    this.drawn = 0;
    this.fps = 0;
    this.fpsWindow = { start: performance.now(), frames: 0 };
    this.buildArm(robot);
    this.buildFixtures(robot);
    this.resetCamera();
    this.bindPicking();
    this.resize = new ResizeObserver(() => this.fit());
    this.resize.observe(container);
    this.fit();
    this.running = true;
    const loop = () => {
      if (!this.running) return;
      this.draw();
      requestAnimationFrame(loop);
    };
    requestAnimationFrame(loop);
  }

  fit() {
    const width = Math.max(1, this.container.clientWidth);
    const height = Math.max(1, this.container.clientHeight);
    this.renderer.setSize(width, height, false);
    this.renderer.domElement.style.width = '100%';
    this.renderer.domElement.style.height = '100%';
    this.camera.aspect = width / height;
    this.camera.updateProjectionMatrix();
    this.dirty = true;
  }

  resetCamera() {
    this.camera.position.set(...HOME_EYE);
    this.controls.target.set(...HOME_TARGET);
    this.controls.update();
    this.dirty = true;
  }

  /** The table, the workspace outline, the safety box and the camera's frustum. */
  buildFixtures(robot) {
    const table = new THREE.Mesh(new THREE.PlaneGeometry(1.4, 1.6), new THREE.MeshLambertMaterial({ color: 0x2a3039 }));
    table.position.set(0.45, 0, -0.0005);
    this.scene.add(table);
    this.workspaceLine = new THREE.LineLoop(new THREE.BufferGeometry(), new THREE.LineBasicMaterial({ color: 0x8a94a3 }));
    this.scene.add(this.workspaceLine);
    const box = robot.safety_box;
    const safety = new THREE.Box3Helper(new THREE.Box3(new THREE.Vector3(...box.min_m), new THREE.Vector3(...box.max_m)), 0xd7b84a);
    safety.name = 'safety-box';
    this.scene.add(safety);
    const cam = robot.camera;
    const m = cam.camera_to_world;
    const eye = [m[0][3], m[1][3], m[2][3]];
    const corners = frustumCorners(cam, 0);
    const points = [];
    for (let k = 0; k < 4; k++) points.push(eye, corners[k], corners[k], corners[(k + 1) % 4]);
    const frustum = new THREE.LineSegments(
      new THREE.BufferGeometry().setFromPoints(points.map((p) => new THREE.Vector3(...p))),
      new THREE.LineBasicMaterial({ color: 0x6fb3ff, transparent: true, opacity: 0.55 }),
    );
    frustum.name = 'camera-frustum';
    this.scene.add(frustum);
    const body = new THREE.Mesh(new THREE.BoxGeometry(0.09, 0.025, 0.025), new THREE.MeshLambertMaterial({ color: 0x6fb3ff }));
    body.position.set(...eye);
    this.scene.add(body);
  }

  /** One cylinder and two spheres per link capsule, posed by `setArm`. */
  buildArm(robot) {
    this.arm = new THREE.Group();
    this.links = robot.home_links.map((link) => {
      const color = link.name === 'tool' ? 0x7b818b : (link.name.startsWith('wrist') || link.name === 'shoulder' || link.name === 'elbow' ? JOINT_COLOR : ARM_COLOR);
      const material = new THREE.MeshLambertMaterial({ color });
      const body = new THREE.Mesh(new THREE.CylinderGeometry(1, 1, 1, 20), material);
      const capA = new THREE.Mesh(new THREE.SphereGeometry(1, 16, 10), material);
      const capB = capA.clone();
      this.arm.add(body, capA, capB);
      return { body, capA, capB };
    });
    this.cup = new THREE.Mesh(new THREE.CylinderGeometry(0.02, 0.012, 0.02, 20), new THREE.MeshLambertMaterial({ color: CUP_OFF }));
    this.arm.add(this.cup);
    this.scene.add(this.arm);
    this.setArm(robot.home_links, false);
  }

  /** Poses the arm from link capsules (world metres) and shows the suction state. */
  setArm(links, suctionOn) {
    links.forEach((link, k) => {
      const parts = this.links[k];
      if (!parts) return;
      const { center, length, quaternion } = capsuleTransform(link.a_m, link.b_m);
      const r = link.radius_m;
      parts.body.position.set(...center);
      parts.body.quaternion.set(...quaternion);
      parts.body.scale.set(r, Math.max(length, 1e-6), r);
      parts.capA.position.set(...link.a_m);
      parts.capB.position.set(...link.b_m);
      parts.capA.scale.setScalar(r);
      parts.capB.scale.setScalar(r);
    });
    const tool = links[links.length - 1];
    if (tool) {
      const { quaternion } = capsuleTransform(tool.a_m, tool.b_m);
      const d = [0, 1, 2].map((i) => tool.b_m[i] - tool.a_m[i]);
      const n = Math.hypot(...d) || 1;
      // The cup sits at the tip, one tool radius past the capsule's end.
      this.cup.position.set(...tool.b_m.map((v, i) => v + (d[i] / n) * tool.radius_m));
      this.cup.quaternion.set(...quaternion);
    }
    this.cup.material.color.setHex(suctionOn ? CUP_ON : CUP_OFF);
    this.suctionOn = suctionOn;
    this.dirty = true;
  }

  /** Rebuilds the object meshes when the scene's objects change (ids, shapes, sizes, colours). */
  setScene(scene) {
    const key = JSON.stringify(scene.objects.map((o) => [o.id, o.category, o.color, o.rgb, o.size]));
    const ws = scene.workspace;
    this.workspaceLine.geometry.setFromPoints([
      new THREE.Vector3(ws.x[0], ws.y[0], 0.0005), new THREE.Vector3(ws.x[1], ws.y[0], 0.0005),
      new THREE.Vector3(ws.x[1], ws.y[1], 0.0005), new THREE.Vector3(ws.x[0], ws.y[1], 0.0005),
    ]);
    if (key !== this.sceneKey) {
      this.sceneKey = key;
      for (const mesh of this.objects.values()) {
        this.scene.remove(mesh);
        mesh.geometry.dispose();
        mesh.material.dispose();
      }
      this.objects.clear();
      for (const object of scene.objects) {
        const mesh = new THREE.Mesh(unitGeometry(object.category), new THREE.MeshLambertMaterial({ color: rgbColor(object), side: THREE.DoubleSide }));
        mesh.scale.set(...object.size);
        mesh.userData.id = object.id;
        this.objects.set(object.id, mesh);
        this.scene.add(mesh);
      }
      this.highlight();
    }
    this.setScenePoses(scene);
  }

  /** Every object where the scene has it (centre and yaw). */
  setScenePoses(scene) {
    for (const object of scene.objects) {
      const mesh = this.objects.get(object.id);
      if (!mesh) continue;
      mesh.position.set(...object.position);
      mesh.quaternion.setFromAxisAngle(new THREE.Vector3(0, 0, 1), object.yaw ?? 0);
    }
    this.dirty = true;
  }

  /** Objects at a sim frame's poses (centre, quaternion `[x, y, z, w]`), and the arm. */
  setFrame(frame, links) {
    for (const o of frame.objects) {
      const mesh = this.objects.get(o.id);
      if (!mesh) continue;
      mesh.position.set(...o.position);
      mesh.quaternion.set(...o.rotation_xyzw);
    }
    if (links) this.setArm(links, frame.suction_on);
  }

  /** Translucent ghosts of the goal's objects, or none. */
  setGoal(goalScene) {
    for (const g of [...this.ghosts.children]) {
      this.ghosts.remove(g);
      g.geometry.dispose();
      g.material.dispose();
    }
    for (const object of goalScene?.objects ?? []) {
      const ghost = new THREE.Mesh(unitGeometry(object.category), new THREE.MeshBasicMaterial({ color: rgbColor(object), transparent: true, opacity: 0.22, depthWrite: false }));
      ghost.scale.set(...object.size);
      ghost.position.set(...object.position);
      ghost.quaternion.setFromAxisAngle(new THREE.Vector3(0, 0, 1), object.yaw ?? 0);
      this.ghosts.add(ghost);
    }
    this.dirty = true;
  }

  /** The arm preview's tool path (world metres), or none. */
  setPath(points) {
    if (this.path) {
      this.scene.remove(this.path);
      this.path.geometry.dispose();
      this.path = null;
    }
    if (points?.length > 1) {
      const geometry = new THREE.BufferGeometry().setFromPoints(points.map((p) => new THREE.Vector3(...p)));
      this.path = new THREE.Line(geometry, new THREE.LineBasicMaterial({ color: 0xffc914 }));
      this.path.name = 'arm-path';
      this.scene.add(this.path);
    }
    this.dirty = true;
  }

  select(id) {
    this.selected = id;
    this.highlight();
  }

  highlight() {
    for (const [id, mesh] of this.objects) mesh.material.emissive?.setHex(id === this.selected ? 0x444444 : 0x000000);
    this.dirty = true;
  }

  bindPicking() {
    const el = this.renderer.domElement;
    let down = null;
    el.addEventListener('pointerdown', (e) => { down = [e.clientX, e.clientY]; });
    el.addEventListener('pointerup', (e) => {
      if (!down || Math.hypot(e.clientX - down[0], e.clientY - down[1]) > 4) return;
      const r = el.getBoundingClientRect();
      const ndc = new THREE.Vector2(((e.clientX - r.left) / r.width) * 2 - 1, -((e.clientY - r.top) / r.height) * 2 + 1);
      const ray = new THREE.Raycaster();
      ray.setFromCamera(ndc, this.camera);
      const hit = ray.intersectObjects([...this.objects.values()], false)[0];
      this.onSelect?.(hit ? hit.object.userData.id : null);
    });
  }

  /** Draws when something changed, and every animation frame while an execution runs. */
  draw() {
    if (this.paused) return;
    const now = performance.now();
    if (this.dirty || this.live) {
      this.renderer.render(this.scene, this.camera);
      this.dirty = false;
      this.drawn += 1;
      this.fpsWindow.frames += 1;
    }
    if (now - this.fpsWindow.start >= 1000) {
      this.fps = (this.fpsWindow.frames * 1000) / (now - this.fpsWindow.start);
      this.fpsWindow = { start: now, frames: 0 };
    }
  }

  /** Frames drawn so far and in the last second. */
  stats() {
    return { drawn: this.drawn, fps: this.fps };
  }
}
