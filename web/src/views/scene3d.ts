// 3D view (three.js, z up): the array's cameras (centre + optical axis cone),
// zones as translucent volumes, tracks as spheres with trails, velocity
// arrows and the 2-sigma uncertainty ellipsoid from the position covariance.
import * as THREE from "three";
import { OrbitControls } from "three/examples/jsm/controls/OrbitControls.js";
import { covarianceEllipsoid, opticalAxis } from "../geometry";
import { trackColorHex } from "./colors";
import { sceneBounds, type SceneData, type SceneView } from "./scene_data";

// WebGL may be missing (headless without GPU, blocked drivers): ask a
// throwaway canvas first so three.js never logs a context error.
export function webglAvailable(): boolean {
  try {
    const canvas = document.createElement("canvas");
    const gl = canvas.getContext("webgl2") ?? canvas.getContext("webgl");
    if (!gl) return false;
    const lose = gl.getExtension("WEBGL_lose_context");
    lose?.loseContext();
    return true;
  } catch {
    return false;
  }
}

interface TrackObjects {
  group: THREE.Group;
  ball: THREE.Mesh;
  ellipsoid: THREE.Mesh;
  arrow: THREE.ArrowHelper;
  trail: THREE.Line;
  label: THREE.Sprite;
}

function textSprite(text: string, color = "#ffffff"): THREE.Sprite {
  const canvas = document.createElement("canvas");
  canvas.width = 256;
  canvas.height = 64;
  const ctx = canvas.getContext("2d");
  if (ctx) {
    ctx.font = "bold 36px sans-serif";
    ctx.fillStyle = color;
    ctx.textBaseline = "middle";
    ctx.fillText(text, 4, 32);
  }
  const texture = new THREE.CanvasTexture(canvas);
  const material = new THREE.SpriteMaterial({ map: texture, depthTest: false, transparent: true });
  const sprite = new THREE.Sprite(material);
  sprite.center.set(0, 0.5);
  return sprite;
}

export class Scene3D implements SceneView {
  private renderer: THREE.WebGLRenderer;
  private scene = new THREE.Scene();
  private camera: THREE.PerspectiveCamera;
  private controls: OrbitControls;
  private staticGroup = new THREE.Group();
  private trackObjects = new Map<number, TrackObjects>();
  private staticKey = "";
  private fitted = false;
  private userMoved = false; // orbiting/zooming by hand: resizes keep the view
  private resizeObserver: ResizeObserver;
  private data: SceneData | null = null;
  private frame = 0;
  private labelScale = 10;

  constructor(private host: HTMLElement) {
    this.renderer = new THREE.WebGLRenderer({ antialias: true });
    this.renderer.setPixelRatio(window.devicePixelRatio || 1);
    this.renderer.setClearColor(0x0b1016);
    this.renderer.domElement.className = "view-canvas";
    host.appendChild(this.renderer.domElement);
    this.camera = new THREE.PerspectiveCamera(50, 1, 0.1, 100000);
    this.camera.up.set(0, 0, 1);
    this.camera.position.set(-120, -160, 120);
    this.controls = new OrbitControls(this.camera, this.renderer.domElement);
    this.controls.enableDamping = false;
    this.controls.addEventListener("change", () => this.render());
    this.controls.addEventListener("start", () => (this.userMoved = true));
    this.scene.add(new THREE.AmbientLight(0xffffff, 0.7));
    const sun = new THREE.DirectionalLight(0xffffff, 0.8);
    sun.position.set(100, -50, 300);
    this.scene.add(sun);
    this.scene.add(this.staticGroup);
    this.renderer.domElement.addEventListener("dblclick", () => this.fit());
    this.resizeObserver = new ResizeObserver(() => {
      this.resize();
      if (!this.userMoved) this.fit();
    });
    this.resizeObserver.observe(host);
    this.resize();
  }

  update(data: SceneData): void {
    this.data = data;
    const key = JSON.stringify([data.cameras.map((c) => [c.id, c.t_wc, c.R_wc]), data.zones, data.points?.length ?? 0]);
    if (key !== this.staticKey) {
      this.staticKey = key;
      this.rebuildStatic(data);
    }
    this.updateTracks(data);
    if (!this.fitted && (data.cameras.length > 0 || data.tracks.length > 0)) this.fit();
    this.render();
  }

  fit(): void {
    if (!this.data) return;
    this.userMoved = false;
    const { min, max } = sceneBounds(this.data);
    const c = new THREE.Vector3((min[0] + max[0]) / 2, (min[1] + max[1]) / 2, (min[2] + max[2]) / 3);
    const span = Math.max(max[0] - min[0], max[1] - min[1], max[2] - min[2], 20);
    this.controls.target.copy(c);
    this.camera.position.set(c.x - span * 0.6, c.y - span * 0.9, c.z + span * 0.7);
    this.camera.far = span * 50;
    this.camera.updateProjectionMatrix();
    this.labelScale = span / 25;
    this.controls.update();
    this.fitted = true;
    this.rebuildStaticLabels();
    this.render();
  }

  resize(): void {
    const w = Math.max(1, this.host.clientWidth);
    const h = Math.max(1, this.host.clientHeight);
    this.renderer.setSize(w, h);
    this.camera.aspect = w / h;
    this.camera.updateProjectionMatrix();
    this.render();
  }

  dispose(): void {
    this.resizeObserver.disconnect();
    cancelAnimationFrame(this.frame);
    this.controls.dispose();
    this.renderer.dispose();
    this.renderer.domElement.remove();
  }

  private render(): void {
    cancelAnimationFrame(this.frame);
    this.frame = requestAnimationFrame(() => this.renderer.render(this.scene, this.camera));
  }

  private rebuildStaticLabels(): void {
    this.staticGroup.traverse((o) => {
      if (o instanceof THREE.Sprite) o.scale.set(this.labelScale * 4, this.labelScale, 1);
    });
  }

  private rebuildStatic(data: SceneData): void {
    this.staticGroup.clear();
    const { min, max } = sceneBounds(data);
    const size = Math.max(max[0] - min[0], max[1] - min[1], 40);
    const step = Math.pow(10, Math.floor(Math.log10(size / 5)));
    const divisions = Math.min(400, Math.ceil(size / step) * 2);
    const grid = new THREE.GridHelper(divisions * step, divisions, 0x2a3a4c, 0x18222e);
    grid.rotation.x = Math.PI / 2; // XZ -> XY plane (z up)
    grid.position.set(Math.round((min[0] + max[0]) / 2 / step) * step, Math.round((min[1] + max[1]) / 2 / step) * step, 0);
    this.staticGroup.add(grid);
    this.staticGroup.add(new THREE.AxesHelper(step * 2));

    for (const cam of data.cameras) {
      if (!cam.t_wc || !cam.R_wc) continue;
      const axis = new THREE.Vector3(...opticalAxis(cam.R_wc)).normalize();
      const pos = new THREE.Vector3(...cam.t_wc);
      const body = new THREE.Mesh(new THREE.BoxGeometry(1.2, 1.2, 1.2), new THREE.MeshLambertMaterial({ color: 0x7fc4ff }));
      body.position.copy(pos);
      this.staticGroup.add(body);
      // field-of-view cone along the optical axis (half angle capped for display)
      const half = Math.min(((cam.fov_deg ?? 120) * Math.PI) / 360, (35 * Math.PI) / 180);
      const len = step;
      const cone = new THREE.Mesh(
        new THREE.ConeGeometry(Math.tan(half) * len * 0.5, len, 24, 1, true),
        new THREE.MeshBasicMaterial({ color: 0x7fc4ff, transparent: true, opacity: 0.08, side: THREE.DoubleSide, depthWrite: false }),
      );
      // ConeGeometry points along +y with its apex at +len/2: flip so the apex sits on the camera
      cone.quaternion.setFromUnitVectors(new THREE.Vector3(0, -1, 0), axis);
      cone.position.copy(pos).addScaledVector(axis, len / 2);
      this.staticGroup.add(cone);
      this.staticGroup.add(new THREE.ArrowHelper(axis, pos, len * 1.2, 0x7fc4ff, len * 0.25, len * 0.12));
      const label = textSprite(cam.id, "#cfe8ff");
      label.position.copy(pos).add(new THREE.Vector3(1.5, 0, 1.5));
      this.staticGroup.add(label);
    }

    if (data.points && data.points.length > 0) {
      const geometry = new THREE.BufferGeometry();
      geometry.setAttribute("position", new THREE.Float32BufferAttribute(data.points.flat(), 3));
      this.staticGroup.add(new THREE.Points(geometry, new THREE.PointsMaterial({ color: 0x9be37b, size: 3, sizeAttenuation: false })));
    }

    for (const z of data.zones) {
      const height = Math.max(0.1, z.zMax - z.zMin);
      let geometry: THREE.BufferGeometry;
      if (z.type === "prism") {
        const shape = new THREE.Shape(z.polygon.map(([x, y]) => new THREE.Vector2(x, y)));
        geometry = new THREE.ExtrudeGeometry(shape, { depth: height, bevelEnabled: false });
        geometry.translate(0, 0, z.zMin);
      } else {
        geometry = new THREE.CylinderGeometry(z.radius, z.radius, height, 48, 1, true);
        geometry.rotateX(Math.PI / 2);
        geometry.translate(z.center[0], z.center[1], z.zMin + height / 2);
      }
      const mesh = new THREE.Mesh(
        geometry,
        new THREE.MeshBasicMaterial({ color: 0xff4040, transparent: true, opacity: 0.1, side: THREE.DoubleSide, depthWrite: false }),
      );
      this.staticGroup.add(mesh);
      this.staticGroup.add(new THREE.LineSegments(new THREE.EdgesGeometry(geometry, 30), new THREE.LineBasicMaterial({ color: 0xff6060 })));
      const label = textSprite(z.id, "#ff9090");
      const anchor = z.type === "prism" ? z.polygon[0] : [z.center[0], z.center[1] + z.radius];
      label.position.set(anchor[0], anchor[1], z.zMax);
      this.staticGroup.add(label);
    }
    this.rebuildStaticLabels();
  }

  private updateTracks(data: SceneData): void {
    const live = new Set<number>();
    for (const t of data.tracks) {
      live.add(t.id);
      let o = this.trackObjects.get(t.id);
      if (!o) {
        const color = trackColorHex(t.id);
        const group = new THREE.Group();
        const ball = new THREE.Mesh(new THREE.SphereGeometry(1, 16, 12), new THREE.MeshLambertMaterial({ color }));
        const ellipsoid = new THREE.Mesh(
          new THREE.SphereGeometry(1, 24, 16),
          new THREE.MeshBasicMaterial({ color, transparent: true, opacity: 0.3, depthWrite: false }),
        );
        const arrow = new THREE.ArrowHelper(new THREE.Vector3(1, 0, 0), new THREE.Vector3(), 1, color);
        const trail = new THREE.Line(new THREE.BufferGeometry(), new THREE.LineBasicMaterial({ color, transparent: true, opacity: 0.8 }));
        const label = textSprite(`T${t.id}`);
        group.add(ball, ellipsoid, arrow, label);
        this.scene.add(group, trail);
        o = { group, ball, ellipsoid, arrow, trail, label };
        this.trackObjects.set(t.id, o);
      }
      const p = new THREE.Vector3(...t.position);
      o.group.position.copy(p);
      const r = Math.max(0.6, this.labelScale * 0.22) * (data.selected === t.id ? 1.6 : 1);
      o.ball.scale.setScalar(r);
      const e = covarianceEllipsoid(t.covariance);
      if (e) {
        o.ellipsoid.visible = true;
        const m = new THREE.Matrix4().makeBasis(
          new THREE.Vector3(...e.axes[0]),
          new THREE.Vector3(...e.axes[1]),
          new THREE.Vector3(...e.axes[0]).cross(new THREE.Vector3(...e.axes[1])),
        );
        o.ellipsoid.quaternion.setFromRotationMatrix(m);
        o.ellipsoid.scale.set(Math.max(1e-3, e.radii[0]), Math.max(1e-3, e.radii[1]), Math.max(1e-3, e.radii[2]));
      } else {
        o.ellipsoid.visible = false;
      }
      const v = new THREE.Vector3(...t.velocity);
      const speed = v.length();
      o.arrow.visible = speed > 1e-3;
      if (speed > 1e-3) {
        o.arrow.setDirection(v.clone().normalize());
        const len = speed * 2; // two seconds ahead
        o.arrow.setLength(len, Math.min(len * 0.3, r * 2), Math.min(len * 0.15, r));
      }
      o.label.position.set(r * 1.5, 0, r * 1.5);
      o.label.scale.set(this.labelScale * 4, this.labelScale, 1);
      const trail = data.trails.get(t.id) ?? [];
      o.trail.geometry.dispose();
      o.trail.geometry = new THREE.BufferGeometry().setFromPoints(trail.map((q) => new THREE.Vector3(...q)));
    }
    for (const [id, o] of this.trackObjects) {
      if (live.has(id)) continue;
      this.scene.remove(o.group, o.trail);
      o.trail.geometry.dispose();
      o.group.traverse((x) => {
        if (x instanceof THREE.Mesh) x.geometry.dispose();
      });
      this.trackObjects.delete(id);
    }
  }
}
