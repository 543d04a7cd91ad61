// oodsim browser view: websocket client, 2-D chart (canvas), panels and controls.
// Coordinates from the server are yards (x east, y north, z up), degrees true and knots.

// How each class is drawn comes with the world message (`classes`, from the class files' [display]):
// colour, symbol size, silhouette; a ship class without a known silhouette is a hull from length/beam.
const CLASS_COLOURS = {};
const SYMBOL_PX = {};
const classOf = (cls) => (state.world && state.world.classes && state.world.classes[cls]) || {};
const LAND = "#3b4a36", WATER = "#16324a", ZONE = "rgba(200,220,240,.35)", BEACON = "#ff7a66";
const MAX_EVENTS = 250;

const state = {
  world: null, frame: null, trails: {}, events: [], selected: null,
  view: { cx: 0, cy: 0, scale: 0.05 }, fitted: false, show3d: false, view3d: null,
  ws: null, sliding: false, lastError: null,
  inspect: { entity: null, data: null, error: null, sentAt: 0 }, // the selected entity's facts and agenda
};
const INSPECT_MS = 700; // ask for the selected entity's facts about 1.4 times a second (never per frame)
window.oodsim = state; // for tests and the console: read-only use, please

const $ = (sel) => document.querySelector(sel);
const canvas = $("#chart");
const ctx = canvas.getContext("2d");

// ------------------------------------------------------------------ websocket
function connect() {
  const ws = new WebSocket(`ws://${location.host}/ws`);
  state.ws = ws;
  ws.onmessage = (ev) => {
    let msg;
    try { msg = JSON.parse(ev.data); } catch { return; }
    if (msg.type === "world") onWorld(msg);
    else if (msg.type === "frame") onFrame(msg);
    else if (msg.type === "ack" && msg.cmd === "inspect") onInspect(msg, null);
    else if (msg.type === "error" && msg.cmd === "inspect") onInspect(null, msg.error);
    else if (msg.type === "ack") showMessage(ackText(msg), "ok");
    else if (msg.type === "error") { state.lastError = msg.error; showMessage(msg.error, "error"); }
  };
  ws.onclose = () => {
    showMessage("connection closed; reconnecting…", "error");
    setTimeout(connect, 1500);
  };
}

function send(cmd) {
  if (state.ws && state.ws.readyState === WebSocket.OPEN) state.ws.send(JSON.stringify(cmd));
}
state.send = send;

function ackText(msg) {
  if (msg.command) {
    const c = msg.command;
    return `${c.entity}: ${c.order}${c.on ? " " + c.on : ""} ordered`;
  }
  if ("paused" in msg) return msg.paused ? "paused" : "running";
  if ("restarts" in msg) return `scenario restarted${msg.out ? " (run folder " + msg.out + ")" : ""}`;
  if ("rate" in msg) return `rate ${msg.rate}×`;
  return `${msg.cmd} done`;
}

let messageTimer = null;
function showMessage(text, kind) {
  const el = $("#message");
  el.textContent = text;
  el.className = kind;
  clearTimeout(messageTimer);
  messageTimer = setTimeout(() => { el.className = ""; }, kind === "error" ? 6000 : 2500);
}

// ------------------------------------------------------------------ messages
function onWorld(w) {
  state.world = w;
  for (const [k, c] of Object.entries(w.classes || {})) { CLASS_COLOURS[k] = c.colour; SYMBOL_PX[k] = c.symbol_px; }
  swatchRules();
  state.fitted = false;
  $("#scenario").textContent = `${w.mode}: ${w.name}${w.world ? " (" + w.world + " world)" : ""}`;
  const can = new Set(w.controls || []);
  for (const b of document.querySelectorAll("button[data-cmd]")) b.disabled = !can.has(b.dataset.cmd);
  for (const b of document.querySelectorAll("button.rate")) b.disabled = !can.has("rate");
  const rp = $("#replay");
  rp.hidden = w.mode !== "replay";
  if (w.replay) {
    const s = $("#slider");
    s.min = Math.floor(w.replay.t0); s.max = Math.ceil(w.replay.t1); s.step = 1;
    $("#slider-end").textContent = fmtTime(w.replay.t1);
  }
  if (state.view3d) state.view3d.setWorld(w);
  state.inspect.sentAt = 0;
  renderInspect();
  legend();
  resize();
}

function onFrame(f) {
  if (f.events_reset) { state.events = []; $("#events").innerHTML = ""; }
  if (f.trails) state.trails = f.trails;
  if (state.frame && f.t < state.frame.t - 1e-6 && !f.trails) state.trails = {};
  state.frame = f;
  for (const e of f.events || []) addEvent(e);
  $("#clock").textContent = fmtTime(f.t);
  $("#rate-info").textContent = f.error ? `error: ${f.error}` : f.finished ? "finished" :
    (f.paused ? "paused" : `${f.achieved_rate ?? f.rate}× real time`);
  renderBanner(f);
  $("#btn-pause").setAttribute("aria-pressed", String(!!f.paused));
  for (const b of document.querySelectorAll("button.rate"))
    b.classList.toggle("active", Math.abs(Number(b.dataset.rate) - f.rate) < 1e-6);
  if (f.mode === "replay" && !state.sliding) $("#slider").value = f.t;
  if (!state.fitted) fit();
  renderEntities();
  renderDecisions();
  if (state.show3d && state.view3d) state.view3d.update(f, state.trails, state.selected);
  else draw();
}

// ------------------------------------------------------------------ faults: what broke, and what goes on
function renderBanner(f) {
  const el = $("#banner"), faults = f.faults || [];
  const lines = faults.map((x) => `${x.part}: ${x.error} (${x.t === null ? "" : "at " + fmtTime(x.t) + ", "}` +
    `${x.off ? "switched off" : x.count + "×"})`);
  let text = "", kind = "";
  if (f.error) { text = [`The simulation has stopped. ${f.error}`, ...lines].join("\n"); kind = "stopped"; }
  else if (lines.length) { text = ["A part of the run failed; the simulation goes on.", ...lines].join("\n"); kind = "faults"; }
  el.hidden = !kind;
  el.className = kind;
  if ($("#banner-text").textContent !== text) $("#banner-text").textContent = text;
  const canRestart = !!(state.world && (state.world.controls || []).includes("restart"));
  $("#btn-restart").hidden = !(f.error && canRestart);
}

// ------------------------------------------------------------------ panels
function fmtTime(t) {
  t = Math.max(0, t || 0);
  const h = Math.floor(t / 3600), m = Math.floor((t % 3600) / 60), s = Math.floor(t % 60);
  return `${String(h).padStart(2, "0")}:${String(m).padStart(2, "0")}:${String(s).padStart(2, "0")}`;
}
const fmt = (v, nd = 0) => (v === null || v === undefined || Number.isNaN(v)) ? "–" : Number(v).toFixed(nd);
const fmtHdg = (v) => (v === null || v === undefined) ? "–" : String(Math.round(v) % 360).padStart(3, "0");

function renderEntities() {
  const body = $("#entities tbody");
  const rows = state.frame ? state.frame.entities : [];
  const html = rows.map((e) => {
    const sel = e.id === state.selected ? " selected" : "";
    return `<tr data-id="${esc(e.id)}" class="${esc(e.side)}${sel}">` +
      `<td class="id"><span class="swatch ${swatchClass(e.cls)}"></span>${esc(e.id)}</td>` +
      `<td class="cls">${esc(e.cls)}</td><td class="num hdg">${fmtHdg(e.heading)}</td>` +
      `<td class="num spd">${fmt(e.speed, 1)}</td><td class="num alt">${fmt(e.z, 0)}</td>` +
      `<td class="status">${esc(e.status)}</td></tr>`;
  }).join("");
  if (body.dataset.html !== html) { body.innerHTML = html; body.dataset.html = html; }
}

// swatch colours as CSS rules .c-<class> (the page's CSP allows no inline styles; CSSOM is fine)
const swatchSheet = new CSSStyleSheet();
document.adoptedStyleSheets = [...document.adoptedStyleSheets, swatchSheet];
const swatchName = (cls) => `c-${String(cls).replace(/[^A-Za-z0-9_-]/g, "_")}`;
const swatchClass = (cls) => (cls in CLASS_COLOURS ? swatchName(cls) : "c-other");
function swatchRules() {
  swatchSheet.replaceSync(Object.entries(CLASS_COLOURS).map(([k, c]) => `.${swatchName(k)} { background: ${c}; }`).join("\n"));
}

function esc(s) {
  return String(s ?? "").replace(/[&<>"']/g, (c) => ({ "&": "&amp;", "<": "&lt;", ">": "&gt;", '"': "&quot;", "'": "&#39;" }[c]));
}

function eventText(e) {
  switch (e.kind) {
    case "order": {
      const parts = [];
      if (e.heading !== e.prev_heading) parts.push(`course ${fmtHdg(e.prev_heading)}→${fmtHdg(e.heading)}`);
      if (e.speed !== e.prev_speed) parts.push(`speed ${fmt(e.prev_speed, 1)}→${fmt(e.speed, 1)} kt`);
      if (e.altitude !== undefined && e.altitude !== null) parts.push(`alt ${fmt(e.altitude, 0)} yd${e.mode ? " (" + e.mode + ")" : ""}`);
      return parts.join(", ") || "order";
    }
    case "command": return `${e.order}${e.on ? " → " + e.on : ""}`;
    case "launch": return `${e.shooter ? "from " + e.shooter + " " : ""}→ ${e.target || "?"}`;
    case "impact": return `→ ${e.target || "?"}${e.flight_time_s !== undefined ? ` after ${fmt(e.flight_time_s, 1)} s` : ""}`;
    case "miss": return `→ ${e.target || "?"}${e.reason ? ` (${e.reason})` : ""}`;
    case "land": case "hover": return `${e.on ? "on " + e.on : ""}`;
    case "takeoff": return `${e.from ? "from " + e.from : ""}`;
    case "collision": return `with ${e.other}`;
    case "refused": return `${e.order || ""}${e.on ? " → " + e.on : ""}: ${e.reason || e.why || ""}`;
    case "fault": return `${e.error || ""}${e.off ? " (switched off; the simulation goes on)" : ""}`;
    case "start": return `scenario ${e.scenario} (seed ${e.seed})`;
    default: {
      const extra = e.target || e.on || e.other || "";
      return extra ? `${extra}` : "";
    }
  }
}

function addEvent(e) {
  state.events.push(e);
  if (state.events.length > 4 * MAX_EVENTS) state.events.splice(0, state.events.length - 2 * MAX_EVENTS);
  const list = $("#events");
  const top = list.firstElementChild;
  // a helicopter reports many small order changes: fold a run of orders of one entity into one line
  const fold = e.kind === "order" && top && top.dataset.kind === "order" && top.dataset.entity === (e.entity || "");
  const li = fold ? top : document.createElement("li");
  const count = fold ? Number(top.dataset.count || 1) + 1 : 1;
  li.dataset.count = String(count);
  li.className = `event ${e.kind}`;
  li.dataset.kind = e.kind;
  li.dataset.entity = e.entity || "";
  li.innerHTML = `<span class="t">${fmtTime(e.t)}</span><span class="kind">${esc(e.kind)}</span>` +
    `<span class="who">${esc(e.entity || "")}</span> <span class="what">${esc(eventText(e))}</span>` +
    (count > 1 ? ` <span class="count">(${count} orders)</span>` : "");
  if (e.why) li.title = e.why;
  if (!fold) list.prepend(li);
  while (list.children.length > MAX_EVENTS) list.lastChild.remove();
}

function renderDecisions() {
  const id = state.selected;
  $("#selected-name").textContent = id ? `— ${id}` : "";
  const box = $("#decisions");
  if (!id) { if (!box.dataset.empty) { box.innerHTML = '<p class="hint">Click a ship to see its latest orders and why.</p>'; box.dataset.empty = "1"; } return; }
  const orders = state.events.filter((e) => e.entity === id && (e.kind === "order" || e.kind === "command")).slice(-6).reverse();
  const html = orders.length ? orders.map((e) => `<div class="decision"><div class="head">${fmtTime(e.t)} ${esc(e.kind === "order" ? eventText(e) : "command: " + eventText(e))}</div>` +
    (e.why ? `<div class="why">${esc(e.why)}</div>` : "") +
    (e.rules && e.rules.length ? `<div class="rules">rules: ${esc(e.rules.join(", "))}</div>` : "") + "</div>").join("")
    : `<p class="hint">No orders for ${esc(id)} yet.</p>`;
  if (box.dataset.html !== html) { box.innerHTML = html; box.dataset.html = html; box.dataset.empty = ""; }
}

// ------------------------------------------------------------------ facts and agenda (live only)
const canInspect = () => !!(state.world && (state.world.controls || []).includes("inspect"));

function requestInspect(force = false) {
  const id = state.selected, now = Date.now();
  if (!id || !canInspect() || !state.ws || state.ws.readyState !== WebSocket.OPEN) return;
  // one request in flight at a time (a lost answer is retried after 3 s)
  if (!force && state.inspect.sentAt && now - state.inspect.sentAt < 3000) return;
  state.inspect.sentAt = now;
  send({ cmd: "inspect", entity: id });
}

function onInspect(msg, error) {
  state.inspect.sentAt = 0;
  if (msg && msg.entity !== state.selected) return; // an answer for a ship no longer selected
  state.inspect.entity = state.selected;
  state.inspect.data = msg;
  state.inspect.error = error;
  renderInspect();
}

function factHtml(text, other) {
  const m = /^\(([^\s()]+)/.exec(text);
  const body = m ? `(<span class="tpl">${esc(m[1])}</span>${esc(text.slice(m[0].length))}` : esc(text);
  return `<div class="fact${other ? " other" : ""}">${body}</div>`;
}

let lastInspectHtml = null;
function renderInspect() {
  const box = $("#inspect"), id = state.selected;
  box.hidden = !id || !state.world;
  if (box.hidden) return;
  let facts, agenda = "", t = "";
  const d = state.inspect.entity === id ? state.inspect.data : null;
  if (!canInspect()) {
    facts = `<p class="hint">Facts and agenda come from a live simulation's engine: not available in the ${esc(state.world.mode)} view.</p>`;
  } else if (state.inspect.entity === id && state.inspect.error) {
    facts = `<p class="hint">${esc(state.inspect.error)}</p>`;
  } else if (!d) {
    facts = `<p class="hint">asking the engine…</p>`;
  } else {
    t = `at ${fmtTime(d.t)}`;
    facts = d.facts.length ? d.facts.map((f, i) => factHtml(f, i >= d.subject)).join("") : `<p class="hint">No facts mention ${esc(id)}.</p>`;
    if (d.more_facts) facts += `<p class="hint">… and ${d.more_facts} more</p>`;
    agenda = d.agenda.length ? d.agenda.map((a) => `<div class="activation${a.mentions ? " mentions" : ""}">${a.salience} ${esc(a.rule)}: ${esc(a.facts)}</div>`).join("")
      : `<p class="hint">Empty: every activation fired in the last decision cycle.</p>`;
    if (d.more_agenda) agenda += `<p class="hint">… and ${d.more_agenda} more</p>`;
  }
  $("#inspect-t").textContent = t;
  const html = facts + "<!-- agenda -->" + agenda;
  if (lastInspectHtml !== html) {
    lastInspectHtml = html;
    $("#facts").innerHTML = facts;
    $("#agenda").innerHTML = agenda || (canInspect() ? "" : '<p class="hint">–</p>');
  }
}

setInterval(() => requestInspect(), INSPECT_MS);

function select(id) {
  const changed = id !== state.selected;
  state.selected = id;
  if (changed) { state.inspect = { entity: null, data: null, error: null, sentAt: 0 }; requestInspect(true); }
  renderInspect();
  renderEntities();
  renderDecisions();
  if (!state.show3d) draw();
}

// ------------------------------------------------------------------ chart view
function resize() {
  const r = canvas.getBoundingClientRect();
  const dpr = window.devicePixelRatio || 1;
  canvas.width = Math.max(1, Math.round(r.width * dpr));
  canvas.height = Math.max(1, Math.round(r.height * dpr));
  ctx.setTransform(dpr, 0, 0, dpr, 0, 0);
  if (state.view3d) state.view3d.resize();
  draw();
}

function bounds() {
  const w = state.world;
  if (w && w.bounds) return w.bounds;
  const es = state.frame ? state.frame.entities.filter((e) => e.x !== null) : [];
  if (!es.length) return [-5000, -5000, 5000, 5000];
  const xs = es.map((e) => e.x), ys = es.map((e) => e.y);
  const pad = 3000;
  return [Math.min(...xs) - pad, Math.min(...ys) - pad, Math.max(...xs) + pad, Math.max(...ys) + pad];
}

function fit() {
  const [x0, y0, x1, y1] = bounds();
  const r = canvas.getBoundingClientRect();
  if (r.width < 2) return;
  state.view.cx = (x0 + x1) / 2; state.view.cy = (y0 + y1) / 2;
  state.view.scale = 0.92 * Math.min(r.width / Math.max(1, x1 - x0), r.height / Math.max(1, y1 - y0));
  state.fitted = !!state.frame;
}

function toScreen(x, y) {
  const r = canvas.getBoundingClientRect(), v = state.view;
  return [r.width / 2 + (x - v.cx) * v.scale, r.height / 2 - (y - v.cy) * v.scale];
}
function toWorld(px, py) {
  const r = canvas.getBoundingClientRect(), v = state.view;
  return [v.cx + (px - r.width / 2) / v.scale, v.cy - (py - r.height / 2) / v.scale];
}

function poly(points, close = true) {
  ctx.beginPath();
  points.forEach(([x, y], i) => { const [px, py] = toScreen(x, y); i ? ctx.lineTo(px, py) : ctx.moveTo(px, py); });
  if (close) ctx.closePath();
}

function drawChart() {
  const w = state.world, r = canvas.getBoundingClientRect();
  const c = w && w.chart;
  ctx.fillStyle = c ? LAND : WATER;
  ctx.fillRect(0, 0, r.width, r.height);
  if (c) {
    ctx.fillStyle = WATER; poly(c.shore); ctx.fill();
    ctx.strokeStyle = "#6f8a66"; ctx.lineWidth = 1; ctx.stroke();
    for (const isl of c.islands) { ctx.fillStyle = LAND; poly(isl); ctx.fill(); ctx.stroke(); }
    ctx.setLineDash([3, 4]); ctx.strokeStyle = ZONE;
    ctx.font = "12px system-ui"; ctx.textAlign = "center"; ctx.textBaseline = "middle";
    for (const z of c.zones) {
      poly(z.poly); ctx.stroke();
      const [px, py] = toScreen(z.center[0], z.center[1]);
      ctx.fillStyle = ZONE; ctx.fillText(`zone ${z.name}${z.water === "restricted" ? " (restricted)" : ""}`, px, py);
    }
    ctx.setLineDash([]);
    for (const b of c.beacons) {
      const [px, py] = toScreen(b.x, b.y);
      ctx.fillStyle = BEACON; ctx.beginPath(); ctx.moveTo(px, py - 6); ctx.lineTo(px + 5, py + 4); ctx.lineTo(px - 5, py + 4); ctx.closePath(); ctx.fill();
      ctx.textAlign = "left"; ctx.fillText(`beacon ${b.name}`, px + 7, py - 6); ctx.textAlign = "center";
    }
  }
  const box = w && w.box;
  if (box) {
    ctx.font = "11px system-ui"; ctx.textAlign = "center"; ctx.textBaseline = "middle";
    for (const e of box.edges) {
      const [x0, y0, x1, y1] = e.rect;
      poly([[x0, y0], [x1, y0], [x1, y1], [x0, y1]]);
      ctx.fillStyle = "rgba(255,255,255,.04)"; ctx.fill();
      ctx.strokeStyle = "rgba(200,220,240,.25)"; ctx.setLineDash([3, 4]); ctx.stroke(); ctx.setLineDash([]);
      const [px, py] = toScreen((x0 + x1) / 2, (y0 + y1) / 2);
      const wide = Math.min(x1 - x0, y1 - y0) * state.view.scale > 40;
      ctx.fillStyle = "rgba(200,220,240,.45)"; if (wide) ctx.fillText(`edge ${e.name}`, px, py);
    }
    const [x0, y0, x1, y1] = box.area;
    poly([[x0, y0], [x1, y0], [x1, y1], [x0, y1]]);
    ctx.strokeStyle = "#9fb3c6"; ctx.lineWidth = 1.5; ctx.stroke(); ctx.lineWidth = 1;
  }
}

function drawScaleBar() {
  const r = canvas.getBoundingClientRect();
  const target = 120 / state.view.scale; // yards in about 120 px
  const steps = [100, 200, 500, 1000, 2000, 5000, 10000, 20000, 50000];
  const yd = steps.find((s) => s >= target) || steps[steps.length - 1];
  const px = yd * state.view.scale, x = 14, y = r.height - 40;
  ctx.strokeStyle = "#dbe4ec"; ctx.lineWidth = 2;
  ctx.beginPath(); ctx.moveTo(x, y); ctx.lineTo(x + px, y); ctx.moveTo(x, y - 4); ctx.lineTo(x, y + 4); ctx.moveTo(x + px, y - 4); ctx.lineTo(x + px, y + 4); ctx.stroke();
  ctx.lineWidth = 1; ctx.fillStyle = "#dbe4ec"; ctx.font = "11px system-ui"; ctx.textAlign = "left";
  ctx.fillText(yd >= 2000 ? `${(yd / 2025.37).toFixed(1)} nmi (${yd} yd)` : `${yd} yd`, x, y - 10);
  // north arrow
  ctx.beginPath(); ctx.moveTo(r.width - 20, 40); ctx.lineTo(r.width - 26, 56); ctx.lineTo(r.width - 14, 56); ctx.closePath(); ctx.fill();
  ctx.textAlign = "center"; ctx.fillText("N", r.width - 20, 66);
}

function drawTrails() {
  const f = state.frame; if (!f) return;
  const now = Object.fromEntries(f.entities.map((e) => [e.id, e]));
  for (const [id, pts] of Object.entries(state.trails)) {
    const e = now[id]; if (!e || !pts.length) continue;
    ctx.strokeStyle = CLASS_COLOURS[e.cls] || "#999"; ctx.globalAlpha = 0.55; ctx.lineWidth = 1.2;
    poly([...pts.map((p) => [p[0], p[1]]), [e.x, e.y]], false); ctx.stroke();
  }
  ctx.globalAlpha = 1; ctx.lineWidth = 1;
}

function drawCpa() {
  const f = state.frame; if (!f || !f.cpa) return;
  const at = Object.fromEntries(f.entities.map((e) => [e.id, e]));
  ctx.font = "11px system-ui"; ctx.textAlign = "center";
  for (const c of f.cpa) {
    const a = at[c.own], b = at[c.other]; if (!a || !b) continue;
    ctx.strokeStyle = "rgba(255,120,90,.85)"; ctx.setLineDash([5, 4]);
    poly([[a.x, a.y], c.own_cpa], false); ctx.stroke();
    poly([[b.x, b.y], c.other_cpa], false); ctx.stroke();
    ctx.setLineDash([]); ctx.lineWidth = 2; poly([c.own_cpa, c.other_cpa], false); ctx.stroke(); ctx.lineWidth = 1;
    const [px, py] = toScreen((c.own_cpa[0] + c.other_cpa[0]) / 2, (c.own_cpa[1] + c.other_cpa[1]) / 2);
    ctx.fillStyle = "#ffb3a7";
    ctx.fillText(`CPA ${Math.round(c.cpa_yd)} yd in ${fmtTime(c.tcpa_s).slice(3)}`, px, py - 8);
  }
}

function shipPath(len, beam) { // bow at -y (screen up) before rotation
  ctx.beginPath();
  ctx.moveTo(0, -len); ctx.lineTo(beam, -len * 0.35); ctx.lineTo(beam, len * 0.8); ctx.lineTo(-beam, len * 0.8); ctx.lineTo(-beam, -len * 0.35);
  ctx.closePath();
}

function drawSymbol(e, px, py) {
  const s = SYMBOL_PX[e.cls] || 7, col = CLASS_COLOURS[e.cls] || "#bbb";
  ctx.save(); ctx.translate(px, py); ctx.rotate((e.heading || 0) * Math.PI / 180);
  ctx.fillStyle = col; ctx.strokeStyle = "#0b1117"; ctx.lineWidth = 1;
  const info = classOf(e.cls), sil = info.silhouette;
  if (sil === "warship") { shipPath(s * 1.4, s * 0.45); ctx.fill(); ctx.stroke(); }
  else if (sil === "carrier") { shipPath(s * 1.4, s * 0.55); ctx.fill(); ctx.stroke(); ctx.fillStyle = "#0b1117"; ctx.fillRect(-s * 0.2, -s * 0.6, s * 0.4, s * 1.1); }
  else if (info.kind === "surface" && info.length) { // any other ship: a hull of her length/beam, exaggerated as the others
    shipPath(s * 1.4, Math.min(s * 0.6, Math.max(s * 0.3, s * 2.5 * info.beam / info.length))); ctx.fill(); ctx.stroke();
  } else if (sil === "helo") {
    ctx.beginPath(); ctx.arc(0, 0, s * 0.55, 0, 2 * Math.PI); ctx.fill(); ctx.stroke();
    ctx.strokeStyle = col; ctx.lineWidth = 1.5; ctx.beginPath(); ctx.moveTo(-s * 1.3, 0); ctx.lineTo(s * 1.3, 0); ctx.moveTo(0, -s * 1.3); ctx.lineTo(0, s * 1.3); ctx.stroke();
  } else if (sil === "missile") { ctx.beginPath(); ctx.moveTo(0, -s * 1.6); ctx.lineTo(s * 0.6, s); ctx.lineTo(-s * 0.6, s); ctx.closePath(); ctx.fill(); }
  else { ctx.beginPath(); ctx.moveTo(0, -s * 1.3); ctx.lineTo(s, 0); ctx.lineTo(0, s * 1.3); ctx.lineTo(-s, 0); ctx.closePath(); ctx.fill(); ctx.stroke(); }
  ctx.restore();
}

function drawEntities() {
  const f = state.frame; if (!f) return;
  ctx.font = "11px system-ui"; ctx.textBaseline = "middle"; ctx.textAlign = "left";
  for (const e of f.entities) {
    if (e.x === null) continue;
    const [px, py] = toScreen(e.x, e.y);
    const col = CLASS_COLOURS[e.cls] || "#bbb";
    // heading vector: where the entity will be in one minute, 18 to 150 px long
    const h = (e.heading || 0) * Math.PI / 180;
    const len = Math.min(150, Math.max(18, (e.speed || 0) * 0.5626 * 60 * state.view.scale));
    ctx.strokeStyle = col; ctx.beginPath(); ctx.moveTo(px, py); ctx.lineTo(px + Math.sin(h) * len, py - Math.cos(h) * len); ctx.stroke();
    drawSymbol(e, px, py);
    if (e.id === state.selected) { ctx.strokeStyle = "#fff"; ctx.lineWidth = 1.5; ctx.beginPath(); ctx.arc(px, py, 16, 0, 2 * Math.PI); ctx.stroke(); ctx.lineWidth = 1; }
    ctx.fillStyle = e.side === "hostile" ? "#ff8f80" : "#dbe4ec";
    const kind = classOf(e.cls).kind, airborne = kind !== undefined && kind !== "surface";
    ctx.fillText(e.id + (airborne ? `  ${Math.round(e.z || 0)} yd${e.status === "on deck" ? " on deck" : ""}` : ""), px + 12, py - 10);
  }
}

function draw() {
  if (state.show3d) return;
  const r = canvas.getBoundingClientRect();
  ctx.clearRect(0, 0, r.width, r.height);
  drawChart();
  drawTrails();
  drawCpa();
  drawEntities();
  drawScaleBar();
}

function legend() {
  $("#legend").innerHTML = Object.keys(CLASS_COLOURS).map((k) => `<span><span class="swatch ${swatchClass(k)}"></span>${esc(k)}</span>`).join("");
}

// pan, zoom, select
let drag = null;
canvas.addEventListener("mousedown", (ev) => { drag = { x: ev.clientX, y: ev.clientY, cx: state.view.cx, cy: state.view.cy, moved: false }; });
window.addEventListener("mousemove", (ev) => {
  if (!drag) return;
  const dx = ev.clientX - drag.x, dy = ev.clientY - drag.y;
  if (Math.abs(dx) + Math.abs(dy) > 3) { drag.moved = true; canvas.classList.add("dragging"); }
  state.view.cx = drag.cx - dx / state.view.scale; state.view.cy = drag.cy + dy / state.view.scale;
  draw();
});
window.addEventListener("mouseup", (ev) => {
  if (drag && !drag.moved && ev.target === canvas) pick(ev);
  drag = null; canvas.classList.remove("dragging");
});
canvas.addEventListener("wheel", (ev) => {
  ev.preventDefault();
  const r = canvas.getBoundingClientRect();
  const [wx, wy] = toWorld(ev.clientX - r.left, ev.clientY - r.top);
  const k = Math.exp(-ev.deltaY * 0.0015);
  state.view.scale = Math.min(20, Math.max(1e-4, state.view.scale * k));
  const [nx, ny] = toWorld(ev.clientX - r.left, ev.clientY - r.top);
  state.view.cx += wx - nx; state.view.cy += wy - ny;
  draw();
}, { passive: false });

function pick(ev) {
  const f = state.frame; if (!f) return;
  const r = canvas.getBoundingClientRect();
  let best = null, bestD = 18;
  for (const e of f.entities) {
    const [px, py] = toScreen(e.x, e.y);
    const d = Math.hypot(px - (ev.clientX - r.left), py - (ev.clientY - r.top));
    if (d < bestD) { best = e.id; bestD = d; }
  }
  select(best);
}

// ------------------------------------------------------------------ controls
$("#entities tbody").addEventListener("click", (ev) => {
  const tr = ev.target.closest("tr[data-id]");
  if (tr) select(tr.dataset.id);
});
$("#btn-pause").addEventListener("click", () => send({ cmd: "pause", paused: !(state.frame && state.frame.paused) }));
for (const b of document.querySelectorAll("button.rate")) b.addEventListener("click", () => send({ cmd: "rate", rate: Number(b.dataset.rate) }));
for (const id of ["#btn-land", "#btn-hover", "#btn-launch", "#btn-fire", "#btn-restart"]) {
  const b = $(id);
  b.addEventListener("click", () => send({ cmd: b.dataset.cmd }));
}
window.addEventListener("keydown", (ev) => {
  if (ev.target instanceof HTMLInputElement || ev.ctrlKey || ev.metaKey || ev.altKey) return;
  if (ev.key === "f" || ev.key === "F") { ev.preventDefault(); if (!$("#btn-fire").disabled) send({ cmd: "fire" }); }
});
$("#btn-fit").addEventListener("click", () => { fit(); draw(); });
const slider = $("#slider");
slider.addEventListener("input", () => { state.sliding = true; $("#clock").textContent = fmtTime(Number(slider.value)); });
slider.addEventListener("change", () => { send({ cmd: "seek", t: Number(slider.value) }); state.sliding = false; });

$("#btn-3d").addEventListener("click", async () => {
  state.show3d = !state.show3d;
  $("#btn-3d").setAttribute("aria-pressed", String(state.show3d));
  $("#view3d").hidden = !state.show3d;
  canvas.hidden = state.show3d;
  if (state.show3d) {
    if (!state.view3d) {
      const mod = await import("./view3d.js");
      state.view3d = mod.createView3d($("#view3d"), { select });
      if (state.world) state.view3d.setWorld(state.world);
    }
    state.view3d.resize();
    if (state.frame) state.view3d.update(state.frame, state.trails, state.selected);
  } else {
    resize();
  }
});

window.addEventListener("resize", resize);
legend();
resize();
connect();
