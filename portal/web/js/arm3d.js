// The arm in 3D (three.js, from npm at build time): shoulder, elbow and wrist as spheres, upper arm
// and forearm as rods, a torso and the floor for orientation. World frame W: z up, metres; three.js
// is y up, so (x, y, z)_W is drawn at (x, z, -y). Drag to turn the view about the shoulder.
import * as THREE from '/assets/vendor/three.module.js';

const toThree = (p) => new THREE.Vector3(p[0], p[2], -p[1]);

export class ArmView {
  constructor(canvas, forward = [0, 1, 0], shoulder = [0, 0, 1.4]) {
    this.canvas = canvas;
    this.ok = true;
    try {
      this.renderer = new THREE.WebGLRenderer({ canvas, antialias: true });
    } catch (e) {
      this.ok = false;
      canvas.setAttribute('aria-label', 'The 3D view needs WebGL, which this browser does not offer; the angles are shown beside it.');
      return;
    }
    this.renderer.setPixelRatio(Math.min(window.devicePixelRatio || 1, 2));
    this.scene = new THREE.Scene();
    this.scene.background = new THREE.Color(0xeef2f6);
    this.scene.add(new THREE.HemisphereLight(0xffffff, 0x8090a0, 2.2));
    const sun = new THREE.DirectionalLight(0xffffff, 1.5);
    sun.position.set(1, 3, 2);
    this.scene.add(sun);
    this.camera = new THREE.PerspectiveCamera(40, 1, 0.05, 20);
    this.forward = new THREE.Vector3(forward[0], forward[2], -forward[1]).normalize();
    this.center = toThree(shoulder).add(new THREE.Vector3(0, -0.25, 0));
    this.yaw = 0.6;  // a three-quarter view: forward movements are not seen end-on
    this.#buildBody(shoulder);
    this.#bindDrag();
    this.#placeCamera();
    this.resize();
    window.addEventListener('resize', () => this.resize());
  }

  #buildBody(shoulder) {
    const skin = (c) => new THREE.MeshStandardMaterial({ color: c, roughness: 0.6, transparent: true, opacity: 1 });
    this.mat = { joint: skin(0x0b5cad), rod: skin(0x4f86c6), hand: skin(0xd9822b) };
    const ball = (r, m) => new THREE.Mesh(new THREE.SphereGeometry(r, 24, 16), m);
    this.shoulder = ball(0.045, this.mat.joint);
    this.elbow = ball(0.04, this.mat.joint);
    this.wrist = ball(0.035, this.mat.hand);
    const rod = () => new THREE.Mesh(new THREE.CylinderGeometry(0.025, 0.025, 1, 16), this.mat.rod);
    this.upper = rod();
    this.fore = rod();
    for (const m of [this.shoulder, this.elbow, this.wrist, this.upper, this.fore]) this.scene.add(m);
    // Torso: a translucent box below and beside the shoulder, facing `forward`.
    const s = toThree(shoulder);
    const torso = new THREE.Mesh(new THREE.BoxGeometry(0.36, 0.6, 0.2),
      new THREE.MeshStandardMaterial({ color: 0x9aa7b4, transparent: true, opacity: 0.35 }));
    const side = new THREE.Vector3().crossVectors(this.forward, new THREE.Vector3(0, 1, 0)).normalize();
    torso.position.copy(s).add(new THREE.Vector3(0, -0.3, 0)).addScaledVector(side, -0.18);
    torso.lookAt(torso.position.clone().add(this.forward));
    this.scene.add(torso);
    const grid = new THREE.GridHelper(4, 20, 0x9aa7b4, 0xcfd8e1);
    grid.position.y = 0;
    this.scene.add(grid);
  }

  #bindDrag() {
    let x0 = null;
    this.canvas.addEventListener('pointerdown', (e) => { x0 = e.clientX; this.canvas.setPointerCapture(e.pointerId); });
    this.canvas.addEventListener('pointerup', () => { x0 = null; });
    this.canvas.addEventListener('pointermove', (e) => {
      if (x0 === null) return;
      this.yaw += (e.clientX - x0) * 0.01;
      x0 = e.clientX;
      this.#placeCamera();
      this.render();
    });
  }

  #placeCamera() {
    const dir = this.forward.clone().applyAxisAngle(new THREE.Vector3(0, 1, 0), this.yaw);
    this.camera.position.copy(this.center).addScaledVector(dir, 1.7).add(new THREE.Vector3(0, 0.3, 0));
    this.camera.lookAt(this.center);
  }

  resize() {
    if (!this.ok) return;
    const w = this.canvas.clientWidth || 600, h = this.canvas.clientHeight || 420;
    this.renderer.setSize(w, h, false);
    this.camera.aspect = w / h;
    this.camera.updateProjectionMatrix();
    this.render();
  }

  #rod(mesh, a, b) {
    const d = new THREE.Vector3().subVectors(b, a);
    mesh.position.copy(a).addScaledVector(d, 0.5);
    mesh.scale.set(1, Math.max(d.length(), 1e-3), 1);
    mesh.quaternion.setFromUnitVectors(new THREE.Vector3(0, 1, 0), d.normalize());
  }

  /// Shows one arm state; `uncertain` greys the arm out (two poses fit: do not trust this one).
  show(s, uncertain) {
    if (!this.ok) return;
    const S = toThree(s.s), E = toThree(s.e), W = toThree(s.w);
    this.shoulder.position.copy(S);
    this.elbow.position.copy(E);
    this.wrist.position.copy(W);
    this.#rod(this.upper, S, E);
    this.#rod(this.fore, E, W);
    for (const [k, c] of [['joint', 0x0b5cad], ['rod', 0x4f86c6], ['hand', 0xd9822b]]) {
      this.mat[k].color.setHex(uncertain ? 0x9aa0a6 : c);
      this.mat[k].opacity = uncertain ? 0.45 : 1;
    }
    this.render();
  }

  render() {
    if (this.ok) this.renderer.render(this.scene, this.camera);
  }
}

/// Plain words for a tracking mode (ArmState flags), as the server says them.
export function modeText(flags) {
  if (flags & 32) return 'uncertain: two arm poses fit';
  if (flags & 4) return 'motion sensor only';
  if (flags & 2) return 'band hidden (bridged)';
  return 'camera and motion sensor';
}

/// Puts the four joint angles (and the mode) into the readout; "uncertain" instead of numbers when
/// the arm's pose is ambiguous.
export function showAngles(s) {
  const uncertain = (s.flags & 32) !== 0;
  for (const k of ['flexion', 'elevation', 'plane', 'rotation']) {
    const el = document.getElementById('r-' + k);
    if (!el) continue;
    el.dataset.value = String(s[k]);
    el.textContent = uncertain ? 'uncertain' : `${Number(s[k]).toFixed(1)}\u00b0`;
    el.classList.toggle('uncertain', uncertain);
  }
  const mode = document.getElementById('r-mode');
  if (mode) mode.textContent = modeText(s.flags);
  return uncertain;
}
