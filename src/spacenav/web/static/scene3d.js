// The 3D view: a procedural Earth, the orbital tracks, conjunction markers, time playback with
// moving objects, and the alert / collision effect when playback passes a dangerous TCA.
// Scene units: 1 unit = 1000 km, axes = ECI (z = Earth's axis, drawn up).

import * as THREE from "three";
import { OrbitControls } from "three/addons/controls/OrbitControls.js";
import { colorOf, elapsed, pc as fmtPc, distance as fmtDistance, utc } from "./format.js";
import { placeLabels } from "./labels.js";

const KM = 1 / 1000; // scene units per km
const EARTH_RADIUS_KM = 6378.137;
const R_E = EARTH_RADIUS_KM * KM;
const DEG = Math.PI / 180;
/** Conjunction labels shown without hovering: the most dangerous ones (highest Pc). */
const MAX_CONJUNCTION_LABELS = 6;
/** A conjunction marker within this many px of the mouse shows its label. */
const HOVER_PX = 14;

const COLORS = {
  nominal: 0xb8c2d6,
  maneuvered: 0x00e5ff,
  danger: 0xff3b30,
  amber: 0xffc233,
  safe: 0x3fdc6a,
  burn: 0xffeb3b,
  satellite: 0xffffff,
};

/** Greenwich mean sidereal angle (rad) at an MJD2000 epoch (IAU 1982, enough for a picture). */
function gmst(mjd2000) {
  const d = mjd2000 - 0.5; // days from J2000.0
  const deg = 280.46061837 + 360.98564736629 * d;
  return ((deg % 360) + 360) % 360 * DEG;
}

/** Unit vector to the Sun in ECI at an MJD2000 epoch (low-precision almanac formula). */
function sunDirection(mjd2000) {
  const d = mjd2000 - 0.5;
  const g = (357.529 + 0.98560028 * d) * DEG;
  const q = 280.459 + 0.98564736 * d;
  const lambda = (q + 1.915 * Math.sin(g) + 0.02 * Math.sin(2 * g)) * DEG;
  const eps = (23.439 - 0.00000036 * d) * DEG;
  return new THREE.Vector3(Math.cos(lambda), Math.cos(eps) * Math.sin(lambda), Math.sin(eps) * Math.sin(lambda));
}

const EARTH_VERTEX = /* glsl */ `
  varying vec3 vLocal;
  varying vec3 vNormalW;
  varying vec3 vViewDir;
  void main() {
    vLocal = normalize(position);
    vec4 world = modelMatrix * vec4(position, 1.0);
    vNormalW = normalize(mat3(modelMatrix) * normal);
    vViewDir = normalize(cameraPosition - world.xyz);
    gl_Position = projectionMatrix * viewMatrix * world;
  }
`;

// Procedural continents: fractal value noise on the unit sphere; no texture is downloaded.
const EARTH_FRAGMENT = /* glsl */ `
  uniform vec3 sunDir;
  varying vec3 vLocal;
  varying vec3 vNormalW;
  varying vec3 vViewDir;
  float hash(vec3 p) {
    p = fract(p * 0.3183099 + 0.1);
    p *= 17.0;
    return fract(p.x * p.y * p.z * (p.x + p.y + p.z));
  }
  float noise(vec3 x) {
    vec3 i = floor(x);
    vec3 f = fract(x);
    f = f * f * (3.0 - 2.0 * f);
    return mix(mix(mix(hash(i + vec3(0, 0, 0)), hash(i + vec3(1, 0, 0)), f.x),
                   mix(hash(i + vec3(0, 1, 0)), hash(i + vec3(1, 1, 0)), f.x), f.y),
               mix(mix(hash(i + vec3(0, 0, 1)), hash(i + vec3(1, 0, 1)), f.x),
                   mix(hash(i + vec3(0, 1, 1)), hash(i + vec3(1, 1, 1)), f.x), f.y), f.z);
  }
  float fbm(vec3 p) {
    float v = 0.0;
    float a = 0.5;
    for (int k = 0; k < 5; k++) {
      v += a * noise(p);
      p = p * 2.03 + vec3(1.7, 9.2, 3.1);
      a *= 0.5;
    }
    return v;
  }
  void main() {
    float h = fbm(vLocal * 1.8 + vec3(3.0)) + 0.18 * (noise(vLocal * 9.0) - 0.5);
    float lat = abs(vLocal.y);
    vec3 deep = vec3(0.02, 0.09, 0.24);
    vec3 shallow = vec3(0.05, 0.25, 0.45);
    vec3 ocean = mix(deep, shallow, smoothstep(0.35, 0.53, h));
    vec3 lowland = vec3(0.2, 0.44, 0.2);
    vec3 highland = vec3(0.45, 0.38, 0.24);
    vec3 land = mix(lowland, highland, smoothstep(0.56, 0.7, h));
    land = mix(land, vec3(0.62, 0.55, 0.38), smoothstep(0.1, 0.3, 1.0 - lat) * smoothstep(0.62, 0.7, h) * 0.4);
    vec3 color = mix(ocean, land, smoothstep(0.5, 0.515, h));
    float ice = smoothstep(0.972, 0.985, lat + 0.05 * (h - 0.5));
    color = mix(color, vec3(0.58, 0.64, 0.7), ice * 0.85);
    float light = dot(normalize(vNormalW), normalize(sunDir));
    float day = smoothstep(-0.15, 0.25, light);
    vec3 lit = color * (0.45 + 0.85 * max(light, 0.0));
    lit = mix(color * 0.45, lit, day);
    float rim = pow(1.0 - max(dot(normalize(vNormalW), normalize(vViewDir)), 0.0), 3.0);
    lit += vec3(0.25, 0.5, 1.0) * rim * 0.55;
    gl_FragColor = vec4(lit, 1.0);
  }
`;

const GLOW_VERTEX = /* glsl */ `
  varying vec3 vNormalW;
  varying vec3 vViewDir;
  void main() {
    vec4 world = modelMatrix * vec4(position, 1.0);
    vNormalW = normalize(mat3(modelMatrix) * normal);
    vViewDir = normalize(cameraPosition - world.xyz);
    gl_Position = projectionMatrix * viewMatrix * world;
  }
`;
const GLOW_FRAGMENT = /* glsl */ `
  varying vec3 vNormalW;
  varying vec3 vViewDir;
  void main() {
    float k = pow(clamp(0.72 + dot(normalize(vNormalW), normalize(vViewDir)), 0.0, 1.0), 4.0);
    gl_FragColor = vec4(0.3, 0.6, 1.0, 1.0) * k * 0.9;
  }
`;

/** A round sprite texture drawn on a canvas (no image files): a dot, a ring, or both. */
function discTexture(style = "dot") {
  const size = 64;
  const canvas = document.createElement("canvas");
  canvas.width = canvas.height = size;
  const ctx = canvas.getContext("2d");
  const c = size / 2;
  ctx.clearRect(0, 0, size, size);
  if (style === "ring" || style === "both") {
    ctx.strokeStyle = "#fff";
    ctx.lineWidth = 6;
    ctx.beginPath();
    ctx.arc(c, c, c - 6, 0, 2 * Math.PI);
    ctx.stroke();
  }
  if (style === "dot" || style === "both") {
    const g = ctx.createRadialGradient(c, c, 0, c, c, style === "both" ? c * 0.45 : c);
    g.addColorStop(0, "rgba(255,255,255,1)");
    g.addColorStop(0.6, "rgba(255,255,255,1)");
    g.addColorStop(1, "rgba(255,255,255,0)");
    ctx.fillStyle = g;
    ctx.beginPath();
    ctx.arc(c, c, style === "both" ? c * 0.45 : c, 0, 2 * Math.PI);
    ctx.fill();
  }
  const texture = new THREE.CanvasTexture(canvas);
  texture.colorSpace = THREE.SRGBColorSpace;
  return texture;
}

function toVec(p) {
  return new THREE.Vector3(p[0] * KM, p[1] * KM, p[2] * KM);
}

function lineFrom(points, material) {
  const positions = new Float32Array(points.length * 3);
  points.forEach((p, i) => {
    positions[3 * i] = p[0] * KM;
    positions[3 * i + 1] = p[1] * KM;
    positions[3 * i + 2] = p[2] * KM;
  });
  const geometry = new THREE.BufferGeometry();
  geometry.setAttribute("position", new THREE.BufferAttribute(positions, 3));
  const line = new THREE.Line(geometry, material);
  if (material.isLineDashedMaterial) line.computeLineDistances();
  return line;
}

/** Index i and weight w such that times[i] <= t <= times[i+1] (clamped). */
function bracket(times, t) {
  const n = times.length;
  if (n < 2 || t <= times[0]) return [0, 0];
  if (t >= times[n - 1]) return [n - 2, 1];
  let lo = 0;
  let hi = n - 1;
  while (hi - lo > 1) {
    const mid = (lo + hi) >> 1;
    if (times[mid] <= t) lo = mid;
    else hi = mid;
  }
  return [lo, (t - times[lo]) / (times[lo + 1] - times[lo])];
}

function interpolate(points, times, t, out) {
  const [i, w] = bracket(times, t);
  const a = points[i];
  const b = points[Math.min(i + 1, points.length - 1)];
  out.set((a[0] + (b[0] - a[0]) * w) * KM, (a[1] + (b[1] - a[1]) * w) * KM, (a[2] + (b[2] - a[2]) * w) * KM);
  return out;
}

export class Scene3D {
  /**
   * @param {HTMLCanvasElement} canvas
   * @param {{labels: HTMLElement, alert: HTMLElement, container: HTMLElement, legend: HTMLElement}} dom
   */
  constructor(canvas, dom) {
    this.canvas = canvas;
    this.dom = dom;
    this.view = null;
    this.time = 0;
    this.needsRender = true;
    this.alertHoldUntil = 0;
    this.lastAlert = null;
    this.onTime = null; // callback(t) when playback moves the time

    this.renderer = new THREE.WebGLRenderer({ canvas, antialias: true, preserveDrawingBuffer: true });
    this.renderer.setPixelRatio(Math.min(window.devicePixelRatio || 1, 2));
    this.renderer.setClearColor(0x02040a, 1);
    this.scene = new THREE.Scene();
    this.camera = new THREE.PerspectiveCamera(40, 1, 0.01, 5000);
    this.camera.up.set(0, 0, 1);
    this.camera.position.set(30, -30, 18);
    this.controls = new OrbitControls(this.camera, canvas);
    this.controls.enableDamping = false;
    this.controls.minDistance = R_E * 1.05;
    this.controls.maxDistance = 400;
    this.controls.addEventListener("change", () => { this.needsRender = true; });

    this.textures = { dot: discTexture("dot"), ring: discTexture("ring"), both: discTexture("both") };
    this._buildStatic();
    this.dynamic = new THREE.Group();
    this.scene.add(this.dynamic);
    this.labels = [];
    this.hovered = null; // the conjunction label under the mouse
    canvas.addEventListener("mousemove", (event) => this._hover(event));
    canvas.addEventListener("mouseleave", () => this._hover(null));

    const resize = () => this.resize();
    new ResizeObserver(resize).observe(dom.container);
    resize();
    const loop = () => {
      this._frame();
      requestAnimationFrame(loop);
    };
    requestAnimationFrame(loop);
  }

  _buildStatic() {
    // stars
    const rng = mulberry32(7);
    const stars = new Float32Array(2400 * 3);
    for (let i = 0; i < 2400; i++) {
      const u = rng() * 2 - 1;
      const phi = rng() * 2 * Math.PI;
      const s = Math.sqrt(1 - u * u);
      stars.set([900 * s * Math.cos(phi), 900 * s * Math.sin(phi), 900 * u], 3 * i);
    }
    const starGeometry = new THREE.BufferGeometry();
    starGeometry.setAttribute("position", new THREE.BufferAttribute(stars, 3));
    this.scene.add(new THREE.Points(starGeometry, new THREE.PointsMaterial({
      color: 0x9fb3d9, size: 1.3, sizeAttenuation: false, transparent: true, opacity: 0.8,
    })));

    // Earth: a group turned by the sidereal angle about the ECI z axis; the sphere's poles on z.
    this.earth = new THREE.Group();
    this.earthUniforms = { sunDir: { value: new THREE.Vector3(1, 0, 0) } };
    const sphere = new THREE.Mesh(
      new THREE.SphereGeometry(R_E, 96, 64),
      new THREE.ShaderMaterial({ uniforms: this.earthUniforms, vertexShader: EARTH_VERTEX, fragmentShader: EARTH_FRAGMENT }),
    );
    sphere.rotation.x = Math.PI / 2; // SphereGeometry's poles are on y
    this.earth.add(sphere);
    this.earth.add(this._graticule());
    this.scene.add(this.earth);
    const glow = new THREE.Mesh(
      new THREE.SphereGeometry(R_E * 1.06, 64, 48),
      new THREE.ShaderMaterial({
        vertexShader: GLOW_VERTEX, fragmentShader: GLOW_FRAGMENT, side: THREE.BackSide,
        blending: THREE.AdditiveBlending, transparent: true, depthWrite: false,
      }),
    );
    this.scene.add(glow);
  }

  /** Latitude / longitude lines every 30 degrees (equator and Greenwich brighter). */
  _graticule() {
    const group = new THREE.Group();
    const r = R_E * 1.002;
    const faint = new THREE.LineBasicMaterial({ color: 0x7fa7d9, transparent: true, opacity: 0.22 });
    const bright = new THREE.LineBasicMaterial({ color: 0x9cc4ff, transparent: true, opacity: 0.5 });
    for (let lat = -60; lat <= 60; lat += 30) {
      const pts = [];
      for (let lon = 0; lon <= 360; lon += 3) {
        pts.push(new THREE.Vector3(
          r * Math.cos(lat * DEG) * Math.cos(lon * DEG), r * Math.cos(lat * DEG) * Math.sin(lon * DEG), r * Math.sin(lat * DEG)));
      }
      group.add(new THREE.Line(new THREE.BufferGeometry().setFromPoints(pts), lat === 0 ? bright : faint));
    }
    for (let lon = 0; lon < 360; lon += 30) {
      const pts = [];
      for (let lat = -90; lat <= 90; lat += 3) {
        pts.push(new THREE.Vector3(
          r * Math.cos(lat * DEG) * Math.cos(lon * DEG), r * Math.cos(lat * DEG) * Math.sin(lon * DEG), r * Math.sin(lat * DEG)));
      }
      group.add(new THREE.Line(new THREE.BufferGeometry().setFromPoints(pts), lon === 0 ? bright : faint));
    }
    return group;
  }

  resize() {
    const rect = this.dom.container.getBoundingClientRect();
    const w = Math.max(1, Math.floor(rect.width));
    const h = Math.max(1, Math.floor(rect.height));
    this.renderer.setSize(w, h, false);
    this.camera.aspect = w / h;
    this.camera.updateProjectionMatrix();
    this.needsRender = true;
  }

  _sprite(color, texture, size, opacity = 1) {
    const sprite = new THREE.Sprite(new THREE.SpriteMaterial({
      map: texture, color, sizeAttenuation: false, transparent: true, opacity, depthWrite: false,
    }));
    sprite.scale.set(size, size, 1);
    sprite.renderOrder = 10;
    return sprite;
  }

  /**
   * A DOM label over the view at a 3D point. Labels are placed by priority (lower first) without
   * overlapping; `shown: false` keeps one hidden until the mouse is over its point.
   */
  _label(text, cls, position, { kind, priority, shown = true }) {
    const div = document.createElement("div");
    div.textContent = text;
    div.className = cls;
    div.dataset.kind = kind;
    div.style.display = "none";
    this.dom.labels.append(div);
    const label = { div, position, kind, priority, shown, visible: false, size: null };
    this.labels.push(label);
    return label;
  }

  _clearDynamic() {
    this.dynamic.traverse((obj) => {
      if (obj.geometry) obj.geometry.dispose();
      if (obj.material) obj.material.dispose();
    });
    this.scene.remove(this.dynamic);
    this.dynamic = new THREE.Group();
    this.scene.add(this.dynamic);
    for (const label of this.labels) label.div.remove();
    this.labels = [];
    this.hovered = null;
  }

  /**
   * Show a situation view (the API's `view`): tracks, conjunctions, burns.
   * @param {object} view
   * @param {{refit?: boolean}} options refit: place the camera for a new situation
   */
  setView(view, { refit = false } = {}) {
    this._clearDynamic();
    this.view = view;
    if (!view) {
      this.needsRender = true;
      return;
    }
    const threshold = view.threshold_pc;
    const maneuvered = view.protected.maneuvered_km;
    const g = this.dynamic;

    this.objectTracks = [];
    (view.objects || []).forEach((obj, k) => {
      const color = colorOf(k);
      const line = lineFrom(obj.positions_km, new THREE.LineBasicMaterial({ color, transparent: true, opacity: 0.55 }));
      g.add(line);
      const marker = this._sprite(color, this.textures.dot, 0.014);
      g.add(marker);
      this.objectTracks.push({ points: obj.positions_km, marker, name: obj.name });
    });

    const nominal = lineFrom(view.protected.nominal_km, maneuvered
      ? new THREE.LineDashedMaterial({ color: COLORS.nominal, dashSize: 0.25, gapSize: 0.18, transparent: true, opacity: 0.8 })
      : new THREE.LineBasicMaterial({ color: COLORS.nominal }));
    g.add(nominal);
    this.protectedTrack = { points: maneuvered || view.protected.nominal_km };
    if (maneuvered) {
      g.add(lineFrom(maneuvered, new THREE.LineBasicMaterial({ color: COLORS.maneuvered })));
      this.ghost = { points: view.protected.nominal_km, marker: this._sprite(COLORS.nominal, this.textures.ring, 0.02, 0.8) };
      g.add(this.ghost.marker);
    } else {
      this.ghost = null;
    }
    this.satellite = this._sprite(maneuvered ? COLORS.maneuvered : COLORS.satellite, this.textures.both, 0.028);
    g.add(this.satellite);
    this.satelliteLabel = this._label(view.protected.name, "sat", new THREE.Vector3(), { kind: "satellite", priority: 0.5 });

    // conjunction markers and the collision effect of each dangerous one
    this.conjunctions = [];
    const list = view.conjunctions || [];
    const byPc = [...list].sort((a, b) => (b.pc ?? -1) - (a.pc ?? -1)); // the most dangerous first
    list.forEach((c) => {
      const level = c.dangerous ? "danger" : (c.pc > threshold / 10 ? "amber" : "safe");
      const color = level === "danger" ? COLORS.danger : level === "amber" ? COLORS.amber : COLORS.safe;
      const position = toVec(c.position_km);
      const marker = this._sprite(color, this.textures.ring, 0.03);
      marker.position.copy(position);
      g.add(marker);
      const core = this._sprite(color, this.textures.dot, 0.009);
      core.position.copy(position);
      g.add(core);
      const effect = new THREE.Mesh(
        new THREE.SphereGeometry(1, 32, 24),
        new THREE.MeshBasicMaterial({
          color: COLORS.danger, transparent: true, opacity: 0.6, blending: THREE.AdditiveBlending, depthWrite: false,
        }),
      );
      effect.position.copy(position);
      effect.visible = false;
      g.add(effect);
      const flash = this._sprite(COLORS.danger, this.textures.dot, 0.08, 0.9);
      flash.position.copy(position);
      flash.visible = false;
      g.add(flash);
      const rank = byPc.indexOf(c);
      const label = this._label(`${c.object} · Pc ${fmtPc(c.pc)}`, level === "danger" ? "danger" : "safe", position,
        { kind: "conjunction", priority: rank, shown: rank < MAX_CONJUNCTION_LABELS });
      this.conjunctions.push({ data: c, position, marker, effect, flash, label });
    });

    // burns: a marker and an arrow along the dv (RTN turned to ECI with the track's tangent)
    (view.burns || []).forEach((b) => {
      const position = toVec(b.position_km);
      const sprite = this._sprite(COLORS.burn, this.textures.both, 0.026);
      sprite.position.copy(position);
      g.add(sprite);
      const dir = this._burnDirection(b, view);
      if (dir) {
        const arrow = new THREE.ArrowHelper(dir, position, 1.4, COLORS.burn, 0.35, 0.18);
        g.add(arrow);
      }
      const dv = Math.hypot(...b.dv_rtn_mps);
      this._label(`burn Δv ${dv.toFixed(3)} m/s`, "", position, { kind: "burn", priority: 1.5 });
    });

    this._legend(view);
    if (refit) this.fit();
    this.setTime(this.time);
  }

  _burnDirection(burn, view) {
    const track = view.protected.maneuvered_km || view.protected.nominal_km;
    const times = view.times_s;
    const [i] = bracket(times, burn.t_s);
    const j = Math.min(i + 1, track.length - 1);
    const a = new THREE.Vector3(...track[Math.max(0, j - 1)]);
    const b = new THREE.Vector3(...track[j]);
    const r = new THREE.Vector3(...burn.position_km).normalize();
    const v = b.sub(a);
    if (v.lengthSq() === 0) return null;
    const n = new THREE.Vector3().crossVectors(r, v).normalize();
    const t = new THREE.Vector3().crossVectors(n, r).normalize();
    const [dr, dt, dn] = burn.dv_rtn_mps;
    const dir = r.multiplyScalar(dr).add(t.multiplyScalar(dt)).add(n.multiplyScalar(dn));
    return dir.lengthSq() > 0 ? dir.normalize() : null;
  }

  _legend(view) {
    const legend = this.dom.legend;
    while (legend.firstChild) legend.removeChild(legend.firstChild);
    const item = (cls, color, text) => {
      const div = document.createElement("div");
      const i = document.createElement("i");
      i.className = cls;
      i.style.borderColor = color;
      if (cls === "dot") i.style.background = color;
      div.append(i, document.createTextNode(text));
      legend.append(div);
    };
    const maneuvered = Boolean(view.protected.maneuvered_km);
    item(maneuvered ? "dashed" : "", "#b8c2d6", `${view.protected.name} without maneuver`);
    if (maneuvered) item("", "#00e5ff", `${view.protected.name} with the selected plan`);
    item("", "#ff9e40", `other objects (${(view.objects || []).length}), one colour each`);
    item("dot", "#ff3b30", "conjunction above the Pc threshold");
    item("dot", "#3fdc6a", "conjunction below it");
    if ((view.burns || []).length) item("dot", "#ffeb3b", "burn (arrow: Δv direction)");
  }

  /** Put the camera outside the protected orbit, looking at the first dangerous conjunction. */
  fit() {
    const view = this.view;
    if (!view) return;
    const pts = view.protected.nominal_km;
    let radius = 0;
    for (const p of pts) radius = Math.max(radius, Math.hypot(...p) * KM);
    const a = new THREE.Vector3(...pts[0]);
    const b = new THREE.Vector3(...pts[Math.min(3, pts.length - 1)]);
    const normal = new THREE.Vector3().crossVectors(a, b).normalize();
    const focus = (view.conjunctions || []).find((c) => c.dangerous) || (view.conjunctions || [])[0];
    const toward = focus ? new THREE.Vector3(...focus.position_km).normalize() : a.clone().normalize();
    if (!Number.isFinite(normal.x) || normal.lengthSq() === 0) normal.set(0, 0, 1);
    const dir = toward.multiplyScalar(0.85).add(normal.multiplyScalar(0.55)).normalize();
    const dist = Math.max(radius, R_E) * 2.6;
    this.controls.target.set(0, 0, 0);
    this.camera.position.copy(dir.multiplyScalar(dist));
    this.controls.update();
    this.needsRender = true;
  }

  /** Turn the camera to look at a conjunction point from outside (keeps the distance). */
  focusOn(positionKm) {
    const dist = this.camera.position.length();
    const dir = new THREE.Vector3(...positionKm).normalize();
    const up = new THREE.Vector3(0, 0, 1);
    const side = new THREE.Vector3().crossVectors(up, dir).normalize().multiplyScalar(0.35);
    this.controls.target.set(0, 0, 0);
    this.camera.position.copy(dir.add(side).normalize().multiplyScalar(dist));
    this.controls.update();
    this.needsRender = true;
  }

  /** Move every object to time t (s from the situation start). */
  setTime(t) {
    this.time = t;
    const view = this.view;
    if (!view) return;
    const times = view.times_s;
    if (this.satellite) {
      interpolate(this.protectedTrack.points, times, t, this.satellite.position);
      this.satelliteLabel.position.copy(this.satellite.position);
    }
    if (this.ghost) interpolate(this.ghost.points, times, t, this.ghost.marker.position);
    for (const track of this.objectTracks || []) interpolate(track.points, times, t, track.marker.position);
    const sidereal = gmst(view.start_mjd2000 + t / 86400);
    this.earth.rotation.z = sidereal;
    this.earthUniforms.sunDir.value.copy(sunDirection(view.start_mjd2000 + t / 86400));
    this.needsRender = true;
  }

  /** Half-width (s) of the time window around a TCA in which the alert and effect are shown. */
  alertWindow() {
    return this.view ? Math.max(90, this.view.duration_s / 150) : 90;
  }

  /** The conjunction whose TCA is within the alert window of t (the closest one), or null. */
  conjunctionAt(t) {
    const w = this.alertWindow();
    let best = null;
    for (const c of this.conjunctions || []) {
      const d = Math.abs(t - c.data.tca_s);
      if (d <= w && (!best || d < Math.abs(t - best.data.tca_s))) best = c;
    }
    return best;
  }

  _updateAlert(now) {
    const view = this.view;
    const active = view ? this.conjunctionAt(this.time) : null;
    const w = this.alertWindow();
    let effectOn = null;
    for (const c of this.conjunctions || []) {
      const inWindow = c.data.dangerous && Math.abs(this.time - c.data.tca_s) <= w;
      c.effect.visible = inWindow;
      c.flash.visible = inWindow;
      if (inWindow) {
        effectOn = c.data.object;
        const phase = (now / 700) % 1; // expanding shell, repeating
        const approach = 1 - Math.abs(this.time - c.data.tca_s) / w; // 1 at TCA
        const radius = (0.08 + 0.55 * phase) * (0.6 + 0.4 * approach);
        c.effect.scale.setScalar(radius);
        c.effect.material.opacity = 0.75 * (1 - phase);
        c.flash.material.opacity = 0.5 + 0.5 * Math.abs(Math.sin(now / 120));
        c.flash.scale.setScalar(0.05 + 0.05 * approach);
        this.needsRender = true;
      }
    }
    this.dom.container.dataset.collision = effectOn || "";
    const alert = this.dom.alert;
    if (active) {
      this.lastAlert = active;
      this.alertHoldUntil = now + 3000;
    }
    const shown = active || (now < this.alertHoldUntil ? this.lastAlert : null);
    if (!shown) {
      if (!alert.hidden) {
        alert.hidden = true;
        alert.dataset.active = "false";
        alert.dataset.object = "";
      }
      return;
    }
    const c = shown.data;
    const threshold = view.threshold_pc;
    const when = utc(c.tca_mjd2000, true);
    const text = c.dangerous
      ? `⚠ Pc ${fmtPc(c.pc)} above threshold ${fmtPc(threshold)} — ${c.object} at TCA ${when} UTC (miss ${fmtDistance(c.miss_m)})`
      : `${c.object} at TCA ${when} UTC: miss ${fmtDistance(c.miss_m)}, Pc ${fmtPc(c.pc)} below threshold ${fmtPc(threshold)}`;
    if (alert.textContent !== text) alert.textContent = text;
    alert.className = `tca-alert ${c.dangerous ? "danger" : "safe"}`;
    alert.dataset.active = c.dangerous ? "danger" : "safe";
    alert.dataset.object = c.object;
    alert.hidden = false;
  }

  /** The label's size in px (measured once it can be: the view must be laid out). */
  _size(label) {
    if (!label.size || !label.size.w) {
      const shown = label.div.style.display;
      label.div.style.display = "";
      label.size = { w: label.div.offsetWidth, h: label.div.offsetHeight };
      label.div.style.display = shown;
    }
    return label.size;
  }

  /** Place the labels of visible points without overlaps, inside the view; hide the others. */
  _updateLabels() {
    const rect = this.dom.container.getBoundingClientRect();
    const v = new THREE.Vector3();
    const wanted = [];
    for (const label of this.labels) {
      if (!label.shown && label !== this.hovered) continue;
      v.copy(label.position).project(this.camera);
      // a point behind the camera, behind the Earth or outside the view has no label
      if (v.z > 1 || Math.abs(v.x) > 1 || Math.abs(v.y) > 1 || this._occluded(label.position)) continue;
      const size = this._size(label);
      wanted.push({ label, x: ((v.x + 1) / 2) * rect.width, y: ((1 - v.y) / 2) * rect.height, ...size });
    }
    wanted.sort((a, b) => (a.label === this.hovered ? -1 : a.label.priority) - (b.label === this.hovered ? -1 : b.label.priority));
    const boxes = placeLabels(wanted, rect.width, rect.height, this._overlayBoxes(rect));
    const placed = new Map(wanted.map((item, k) => [item.label, boxes[k]]));
    for (const label of this.labels) {
      const box = placed.get(label) || null;
      const visible = box !== null;
      if (visible !== label.visible) {
        label.div.style.display = visible ? "" : "none";
        label.visible = visible;
      }
      if (visible) {
        label.div.style.left = `${box.x}px`;
        label.div.style.top = `${box.y}px`;
      }
    }
  }

  /** The boxes of the legend and the TCA alert over the view (relative to it): no label covers them. */
  _overlayBoxes(rect) {
    const boxes = [];
    for (const node of [this.dom.legend, this.dom.alert]) {
      if (!node || node.hidden) continue;
      const r = node.getBoundingClientRect();
      if (r.width && r.height) boxes.push({ x: r.left - rect.left, y: r.top - rect.top, w: r.width, h: r.height });
    }
    return boxes;
  }

  /** Show the label of the conjunction marker under the mouse (event null: the mouse left). */
  _hover(event) {
    let best = null;
    if (event) {
      const rect = this.canvas.getBoundingClientRect();
      const mx = event.clientX - rect.left;
      const my = event.clientY - rect.top;
      const v = new THREE.Vector3();
      let bestD = HOVER_PX;
      for (const c of this.conjunctions || []) {
        v.copy(c.position).project(this.camera);
        const d = Math.hypot(((v.x + 1) / 2) * rect.width - mx, ((1 - v.y) / 2) * rect.height - my);
        if (v.z <= 1 && d < bestD) {
          bestD = d;
          best = c.label;
        }
      }
    }
    if (best !== this.hovered) {
      this.hovered = best;
      this.needsRender = true;
    }
  }

  _occluded(point) {
    const cam = this.camera.position;
    const d = new THREE.Vector3().subVectors(point, cam);
    const len = d.length();
    d.divideScalar(len);
    const tca = -cam.dot(d); // closest approach of the sight line to the Earth's centre
    if (tca < 0 || tca > len) return false;
    const closest = cam.clone().addScaledVector(d, tca);
    return closest.length() < R_E;
  }

  /** Playback: advance by dt (s of situation time) and report the new time. */
  advance(dt) {
    if (!this.view) return;
    const t = Math.min(this.view.duration_s, this.time + dt);
    this.setTime(t);
    if (this.onTime) this.onTime(t);
  }

  _frame() {
    const now = performance.now();
    if (this.player) this.player(now);
    this._updateAlert(now);
    if (!this.needsRender) return;
    this.needsRender = false;
    this.renderer.render(this.scene, this.camera);
    this._updateLabels();
  }

  /** Seconds from the situation start as a label "UTC (T+hh:mm:ss)". */
  timeLabel(t) {
    if (!this.view) return "—";
    return `${utc(this.view.start_mjd2000 + t / 86400)} UTC  ${elapsed(t)}`;
  }
}

function mulberry32(seed) {
  let a = seed >>> 0;
  return () => {
    a = (a + 0x6d2b79f5) >>> 0;
    let t = a;
    t = Math.imul(t ^ (t >>> 15), t | 1);
    t ^= t + Math.imul(t ^ (t >>> 7), t | 61);
    return ((t ^ (t >>> 14)) >>> 0) / 4294967296;
  };
}
