// oodsim 3-D view: ships on the water, the helo on deck or in the air, missiles climbing and chasing.
// three.js is vendored in ./vendor (no network needed). Mapping: sim (x east, y north, z up) yards
// -> three (x, z, -y). Horizontal sizes of symbols are exaggerated (SIZE_K) so they show at chart
// distances; heights and altitudes are true.

import * as THREE from "./vendor/three.module.min.js";

// Colours, hulls and silhouettes come with the world message (`classes`, the class files' [display]).
let CLASSES = {};
const info = (cls) => CLASSES[cls] || {};
const colourOf = (cls) => info(cls).colour ?? 0xbbbbbb;
// length, beam, deck height (yd): the class's 3-D hull, else for any ship one from her length and beam
function hullOf(cls) {
  const c = info(cls);
  if (c.hull_3d) return c.hull_3d;
  return c.kind === "surface" && c.length ? [c.length, c.beam, Math.max(6, 0.6 * c.beam)] : null;
}
const SIZE_K = 3;
const LABEL_W = 0.16; // label sprite width, fraction of the view height (no size attenuation)

const P = (x, y, z) => new THREE.Vector3(x, z || 0, -y);

function stub(el, why) {
  el.innerHTML = `<p class="note">3-D view unavailable: ${why}</p>`;
  const nop = () => {};
  return { setWorld: nop, update: nop, resize: nop, available: false };
}

export function createView3d(el, { select }) {
  let renderer;
  try {
    renderer = new THREE.WebGLRenderer({ antialias: true });
  } catch (err) {
    return stub(el, "this browser offers no WebGL");
  }
  renderer.setPixelRatio(window.devicePixelRatio || 1);
  el.appendChild(renderer.domElement);
  const scene = new THREE.Scene();
  scene.background = new THREE.Color(0x0d1620);
  scene.fog = new THREE.Fog(0x0d1620, 20000, 60000);
  const camera = new THREE.PerspectiveCamera(45, 1, 5, 200000);
  scene.add(new THREE.HemisphereLight(0xcfe6ff, 0x203040, 1.2));
  const sun = new THREE.DirectionalLight(0xffffff, 1.4);
  sun.position.set(3000, 6000, 2000);
  scene.add(sun);
  const worldGroup = new THREE.Group();
  scene.add(worldGroup);
  const entities = new Map(); // id -> {group, label, cls}
  const trails = new Map(); // id -> THREE.Line
  const orbit = { az: -0.6, el: 0.45, dist: 6000, target: new THREE.Vector3() };
  let pending = false, selected = null, followTarget = null;

  function requestRender() {
    if (pending) return;
    pending = true;
    requestAnimationFrame(() => { pending = false; placeCamera(); renderer.render(scene, camera); });
  }

  function placeCamera() {
    const t = followTarget || orbit.target;
    const c = Math.cos(orbit.el);
    camera.position.set(t.x + orbit.dist * c * Math.sin(orbit.az), t.y + orbit.dist * Math.sin(orbit.el),
      t.z + orbit.dist * c * Math.cos(orbit.az));
    camera.lookAt(t);
  }

  function resize() {
    const r = el.getBoundingClientRect();
    if (r.width < 2 || r.height < 2) return;
    renderer.setSize(r.width, r.height, false);
    renderer.domElement.style.width = "100%";
    renderer.domElement.style.height = "100%";
    camera.aspect = r.width / r.height;
    camera.updateProjectionMatrix();
    requestRender();
  }

  function shapeOf(ring) {
    const s = new THREE.Shape();
    ring.forEach(([x, y], i) => (i ? s.lineTo(x, y) : s.moveTo(x, y)));
    return s;
  }

  function flat(shape, colour, height) {
    const g = new THREE.ShapeGeometry(shape);
    g.rotateX(-Math.PI / 2); // shape (x, y) -> (x, 0, -y)
    const m = new THREE.Mesh(g, new THREE.MeshLambertMaterial({ color: colour, side: THREE.DoubleSide }));
    m.position.y = height;
    return m;
  }

  function outline(points, colour, height) {
    const g = new THREE.BufferGeometry().setFromPoints(points.map(([x, y]) => P(x, y, height)));
    return new THREE.LineLoop(g, new THREE.LineBasicMaterial({ color: colour }));
  }

  function setWorld(w) {
    CLASSES = w.classes || {};
    worldGroup.clear();
    const b = w.bounds || [-10000, -10000, 10000, 10000];
    const cx = (b[0] + b[2]) / 2, cy = (b[1] + b[3]) / 2, span = Math.max(b[2] - b[0], b[3] - b[1], 4000);
    if (w.chart) {
      const land = new THREE.Mesh(new THREE.PlaneGeometry(span * 4, span * 4).rotateX(-Math.PI / 2),
        new THREE.MeshLambertMaterial({ color: 0x3b4a36 }));
      land.position.set(cx, -2, -cy);
      worldGroup.add(land);
      const water = shapeOf(w.chart.shore);
      for (const isl of w.chart.islands) water.holes.push(shapeOf(isl));
      worldGroup.add(flat(water, 0x1d4a6e, 0));
      worldGroup.add(outline(w.chart.shore, 0x6f8a66, 1));
      for (const isl of w.chart.islands) {
        const g = new THREE.ExtrudeGeometry(shapeOf(isl), { depth: 25, bevelEnabled: false });
        g.rotateX(-Math.PI / 2);
        worldGroup.add(new THREE.Mesh(g, new THREE.MeshLambertMaterial({ color: 0x55704a })));
      }
      for (const bc of w.chart.beacons) {
        const m = new THREE.Mesh(new THREE.ConeGeometry(25, 90, 8), new THREE.MeshLambertMaterial({ color: 0xff7a66 }));
        m.position.copy(P(bc.x, bc.y, 45));
        worldGroup.add(m);
      }
    } else {
      const sea = new THREE.Mesh(new THREE.PlaneGeometry(span * 6, span * 6).rotateX(-Math.PI / 2),
        new THREE.MeshLambertMaterial({ color: 0x1d4a6e }));
      sea.position.set(cx, 0, -cy);
      worldGroup.add(sea);
    }
    if (w.box) {
      const [x0, y0, x1, y1] = w.box.area;
      worldGroup.add(outline([[x0, y0], [x1, y0], [x1, y1], [x0, y1]], 0x9fb3c6, 2));
      for (const e of w.box.edges) {
        const [a, bb, c, d] = e.rect;
        worldGroup.add(outline([[a, bb], [c, bb], [c, d], [a, d]], 0x44566a, 1));
      }
    }
    orbit.target.set(cx, 0, -cy);
    orbit.dist = span * 0.9;
    requestRender();
  }

  function label(text) {
    const c = document.createElement("canvas");
    c.width = 256; c.height = 64;
    const g = c.getContext("2d");
    g.font = "28px system-ui"; g.fillStyle = "#dbe4ec"; g.textBaseline = "middle";
    g.fillText(text, 4, 32);
    const sp = new THREE.Sprite(new THREE.SpriteMaterial({ map: new THREE.CanvasTexture(c), depthTest: false, transparent: true, sizeAttenuation: false }));
    sp.userData.text = text;
    return sp;
  }

  function makeEntity(e) {
    const colour = colourOf(e.cls), hullDims = hullOf(e.cls), sil = info(e.cls).silhouette;
    const mat = new THREE.MeshLambertMaterial({ color: colour });
    const g = new THREE.Group();
    if (hullDims) {
      const [len, beam, deck] = hullDims;
      const hull = new THREE.Mesh(new THREE.BoxGeometry(beam * SIZE_K, deck, len * SIZE_K), mat);
      hull.position.y = deck / 2;
      const bow = new THREE.Mesh(new THREE.ConeGeometry(beam * SIZE_K / 2, len * SIZE_K * 0.25, 4), mat);
      bow.rotation.x = -Math.PI / 2; bow.position.set(0, deck / 2, -len * SIZE_K * 0.62);
      const island = new THREE.Mesh(new THREE.BoxGeometry(beam * SIZE_K * 0.25, deck * 1.6, len * SIZE_K * 0.15),
        new THREE.MeshLambertMaterial({ color: 0x8899aa }));
      island.position.set(sil === "carrier" ? beam * SIZE_K * 0.35 : 0, deck * 1.6, 0);
      g.add(hull, bow, island);
    } else if (sil === "helo") {
      const body = new THREE.Mesh(new THREE.SphereGeometry(6 * SIZE_K, 12, 8), mat);
      body.scale.set(0.6, 0.5, 1.2); body.position.y = 3 * SIZE_K;
      const rotor = new THREE.Mesh(new THREE.CylinderGeometry(9 * SIZE_K, 9 * SIZE_K, 0.6, 20),
        new THREE.MeshLambertMaterial({ color: 0xbfe8c9, transparent: true, opacity: 0.6 }));
      rotor.position.y = 6 * SIZE_K;
      g.add(body, rotor);
    } else if (sil === "missile") {
      const body = new THREE.Mesh(new THREE.ConeGeometry(1.5 * SIZE_K, 10 * SIZE_K, 8), mat);
      body.rotation.x = -Math.PI / 2; // nose along -z (north) before heading/pitch
      g.add(body);
    } else {
      const body = new THREE.Mesh(new THREE.ConeGeometry(5 * SIZE_K, 16 * SIZE_K, 3), mat);
      body.rotation.x = -Math.PI / 2;
      g.add(body);
    }
    g.traverse((o) => { o.userData.entity = e.id; });
    const lb = label(e.id);
    lb.scale.set(LABEL_W, LABEL_W / 4, 1);
    scene.add(g, lb);
    return { group: g, label: lb, cls: e.cls };
  }

  function trailLine(id, pts, e) {
    let line = trails.get(id);
    const points = pts.map((p) => P(p[0], p[1], p[2] || 0));
    points.push(P(e.x, e.y, e.z || 0));
    if (!line) {
      line = new THREE.Line(new THREE.BufferGeometry(), new THREE.LineBasicMaterial({ color: colourOf(e.cls), transparent: true, opacity: 0.7 }));
      trails.set(id, line);
      scene.add(line);
    }
    line.geometry.dispose();
    line.geometry = new THREE.BufferGeometry().setFromPoints(points);
  }

  function update(frame, trailData, sel) {
    selected = sel;
    const seen = new Set();
    let sx = 0, sy = 0, n = 0;
    for (const e of frame.entities) {
      if (e.x === null) continue;
      seen.add(e.id);
      let ent = entities.get(e.id);
      if (!ent) { ent = makeEntity(e); entities.set(e.id, ent); }
      ent.group.position.copy(P(e.x, e.y, e.z || 0));
      const pitch = e.cls === "SAM" || e.cls === "AIR" ? ((e.pitch || 0) * Math.PI) / 180 : 0; // nose up > 0
      ent.group.rotation.set(pitch, -((e.heading || 0) * Math.PI) / 180, 0, "YXZ");
      const kind = info(e.cls).kind, airborne = kind !== undefined && kind !== "surface";
      const text = `${e.id}${airborne ? " " + Math.round(e.z || 0) + " yd" : ""}`;
      if (ent.label.userData.text !== text) {
        scene.remove(ent.label); ent.label.material.map.dispose(); ent.label.material.dispose();
        ent.label = label(text); ent.label.scale.set(LABEL_W, LABEL_W / 4, 1); scene.add(ent.label);
      }
      ent.label.position.copy(P(e.x, e.y, (e.z || 0) + 60));
      ent.label.center.set(0, 0);
      if (trailData && trailData[e.id]) trailLine(e.id, trailData[e.id], e);
      if (hullOf(e.cls)) { sx += e.x; sy += e.y; n += 1; }
      if (e.id === selected) followTarget = P(e.x, e.y, e.z || 0);
    }
    if (!selected || !seen.has(selected)) followTarget = null;
    for (const [id, ent] of entities) {
      if (!seen.has(id)) { scene.remove(ent.group, ent.label); entities.delete(id); }
    }
    for (const [id, line] of trails) {
      if (!seen.has(id)) { scene.remove(line); line.geometry.dispose(); trails.delete(id); }
    }
    if (n && !followTarget) orbit.target.lerp(P(sx / n, sy / n, 0), 0.2);
    requestRender();
  }

  // orbit with the mouse, zoom with the wheel, click to select
  let drag = null;
  const dom = renderer.domElement;
  dom.addEventListener("mousedown", (ev) => { drag = { x: ev.clientX, y: ev.clientY, az: orbit.az, el: orbit.el, moved: false }; });
  window.addEventListener("mousemove", (ev) => {
    if (!drag) return;
    const dx = ev.clientX - drag.x, dy = ev.clientY - drag.y;
    if (Math.abs(dx) + Math.abs(dy) > 3) drag.moved = true;
    orbit.az = drag.az - dx * 0.005;
    orbit.el = Math.min(1.5, Math.max(0.03, drag.el + dy * 0.005));
    requestRender();
  });
  window.addEventListener("mouseup", (ev) => {
    if (drag && !drag.moved && ev.target === dom) {
      const r = dom.getBoundingClientRect();
      const ray = new THREE.Raycaster();
      ray.setFromCamera(new THREE.Vector2(((ev.clientX - r.left) / r.width) * 2 - 1, -((ev.clientY - r.top) / r.height) * 2 + 1), camera);
      const hit = ray.intersectObjects([...entities.values()].map((e) => e.group), true)[0];
      select(hit ? hit.object.userData.entity : null);
    }
    drag = null;
  });
  dom.addEventListener("wheel", (ev) => {
    ev.preventDefault();
    orbit.dist = Math.min(150000, Math.max(150, orbit.dist * Math.exp(ev.deltaY * 0.0015)));
    requestRender();
  }, { passive: false });

  resize();
  return { setWorld, update, resize, available: true };
}
