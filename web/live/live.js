// The live page: draws each state the server sends (/events, or /state once) as SVG and as
// words. The page flags: ?once (fetch /state once, no stream: a headless browser's dump then
// returns) and ?t=SECONDS (a replayed log's state at that time).
"use strict";

const SVG = "http://www.w3.org/2000/svg";
const params = new URLSearchParams(location.search);
const $ = (id) => document.getElementById(id);

function el(name, attrs, parent) {
  const e = document.createElementNS(SVG, name);
  for (const k in attrs) e.setAttribute(k, attrs[k]);
  if (parent) parent.appendChild(e);
  return e;
}

function fmt(v, digits) {
  return v === null || v === undefined || !isFinite(v) ? "–" : Number(v).toFixed(digits);
}
// Six significant digits: the page's calibration figures (the test reads them back).
function sig(v) {
  return v === null || v === undefined ? "–" : Number(v).toPrecision(6);
}

// ---- the coverage map: two discs, z >= 0 seen from +Z (left), z < 0 (right); equal-area.
const DISCS = [{ cx: 110, cy: 122, r: 93, label: "Z up" }, { cx: 330, cy: 122, r: 93, label: "Z down" }];

function project(d) {
  const disc = DISCS[d[2] >= -1e-9 ? 0 : 1];
  const rho = disc.r * Math.sqrt(Math.max(0, 1 - Math.abs(d[2])));
  const h = Math.hypot(d[0], d[1]);
  const ux = h > 1e-9 ? d[0] / h : 0, uy = h > 1e-9 ? d[1] / h : 0;
  return [disc.cx + rho * ux, disc.cy - rho * uy];
}

function drawSphere(s) {
  const svg = $("sphere");
  while (svg.childNodes.length > 1) svg.removeChild(svg.lastChild);
  for (const d of DISCS) {
    el("circle", { class: "disc", cx: d.cx, cy: d.cy, r: d.r + 12 }, svg);
    el("text", { x: d.cx, y: 9, "text-anchor": "middle" }, svg).textContent = d.label;
    el("text", { x: d.cx + d.r + 14, y: d.cy + 4 }, svg).textContent = "+X";
  }
  const cov = s.coverage;
  cov.cells.forEach((c, i) => {
    const [x, y] = project(c.direction);
    let cls = "cell";
    if (c.poses > 0) cls += " covered";
    if (i === cov.suggested_cell) cls += " next";
    const circle = el("circle", { class: cls, cx: x, cy: y, r: 12, "data-cell": c.name }, svg);
    el("title", {}, circle).textContent = `${c.name}: ${c.poses} pose${c.poses === 1 ? "" : "s"}`;
  });
  const sds = cov.pose_list.map((p) => p.accel_sd).filter((v) => v > 0).sort((a, b) => a - b);
  const median = sds.length ? sds[Math.floor(sds.length / 2)] : 1;
  for (const p of cov.pose_list) {
    const [x, y] = project(p.direction);
    // Steadier than the median hold: darker.
    const q = p.accel_sd > 0 ? Math.min(1, Math.max(0.25, median / p.accel_sd)) : 1;
    el("circle", { class: "pose", cx: x, cy: y, r: 3.5, "fill-opacity": q.toFixed(2) }, svg);
  }
  const d = cov.current_direction;
  if (d && Math.hypot(d[0], d[1], d[2]) > 0.5) {
    const [x, y] = project(d);
    el("circle", { class: "now", cx: x, cy: y, r: 6 }, svg);
  }
}

function cellTable(s) {
  const body = $("cell-table").tBodies[0];
  body.textContent = "";
  for (const c of s.coverage.cells) {
    const tr = body.insertRow();
    tr.insertCell().textContent = c.name;
    const td = tr.insertCell();
    td.className = "num";
    td.textContent = c.poses;
  }
}

// ---- the hold: a ring filling to min_hold_s (or the still start's length).
function holdWords(s) {
  const h = s.hold;
  switch (h.state) {
    case "waiting for data":
      return "Waiting for data.";
    case "still start":
      return `Still start: keep the sensor still ${fmt(h.still_start_remaining_s, 1)} s more ` +
        `(of ${fmt(h.still_start_s, 1)} s${h.still_start_restarts ? `; restarted ${h.still_start_restarts} times` : ""}).`;
    case "hold still":
      return h.still_for_s < h.min_hold_s
        ? `Holding still ${fmt(h.still_for_s, 1)} s of the ${fmt(h.min_hold_s, 1)} s a pose needs.`
        : `Held ${fmt(h.still_for_s, 1)} s: pose captured, turn to the next direction.`;
    default:
      return "Moving.";
  }
}

function drawRing(s) {
  const h = s.hold;
  let frac = 0, label = "";
  if (h.state === "still start") {
    frac = 1 - h.still_start_remaining_s / Math.max(1e-9, h.still_start_s);
    label = `${fmt(h.still_start_remaining_s, 1)} s`;
  } else if (h.state === "hold still") {
    frac = h.still_for_s / Math.max(1e-9, h.min_hold_s);
    label = `${fmt(h.still_for_s, 1)} s`;
  } else if (h.state === "moving") {
    label = "moving";
  }
  frac = Math.max(0, Math.min(1, frac));
  const arc = $("ring-arc"), len = 2 * Math.PI * 48;
  arc.setAttribute("stroke-dasharray", `${(frac * len).toFixed(1)} ${len.toFixed(1)}`);
  arc.setAttribute("class", h.state === "moving" ? "arc moving" : "arc");
  $("ring-label").textContent = label;
}

// ---- the fit: amplification per parameter, bars on a log scale; weak ones in red.
function drawAmp(s) {
  const svg = $("amp");
  while (svg.childNodes.length > 1) svg.removeChild(svg.lastChild);
  const amp = s.fit.amplification, weak = new Set(s.fit.weak_parameters);
  // From 0.1 (a parameter better determined than one pose's noise) up, on a log scale.
  const top = Math.log10(Math.max(100, ...amp.map((a) => a.value)) / 0.1);
  amp.forEach((a, i) => {
    const v = Math.log10(Math.max(0.1, a.value) / 0.1);
    const x = 8 + i * 32, hgt = Math.max(1, (v / top) * 95);
    el("rect", { class: weak.has(a.name) ? "bar weak" : "bar", x, y: 105 - hgt, width: 22, height: hgt }, svg);
    el("text", { x: x + 11, y: 122, "text-anchor": "middle" }, svg).textContent = a.name;
  });
}

function fitWords(s) {
  const f = s.fit;
  switch (f.status) {
    case "fitted":
      return `RMSE of |a| − g ${fmt(f.rmse_g, 6)} g over ${f.poses} poses; worst noise ` +
        `amplification ${fmt(f.worst_amplification, 1)}.`;
    case "exact":
      return `${f.poses} poses fit the 9 parameters exactly: no residual yet; worst noise ` +
        `amplification ${fmt(f.worst_amplification, 1)}.`;
    case "failed":
      return `No fit yet: ${f.message}`;
    default:
      return `The fit runs from ${f.min_poses} poses.`;
  }
}

// ---- the gyroscope: rotation about each axis against the need.
function drawRotation(s) {
  const svg = $("rotation");
  while (svg.childNodes.length > 1) svg.removeChild(svg.lastChild);
  const r = s.rotation, full = Math.max(r.min_deg * 1.5, ...r.deg, 1);
  ["x", "y", "z"].forEach((axis, i) => {
    const y = 8 + i * 26;
    el("text", { x: 4, y: y + 13 }, svg).textContent = axis;
    el("rect", { class: "bar", x: 20, y, width: Math.max(1, (r.deg[i] / full) * 270), height: 16 }, svg);
  });
  const nx = 20 + (r.min_deg / full) * 270;
  el("line", { class: "need", x1: nx, x2: nx, y1: 4, y2: 86 }, svg);
}

function rotationWords(s) {
  const r = s.rotation;
  if (!r.has_gyro) return `No gyroscope columns (${r.motions} motions between holds).`;
  return `${r.motions} motion${r.motions === 1 ? "" : "s"} between holds; about x ` +
    `${fmt(r.deg[0], 0)}°, y ${fmt(r.deg[1], 0)}°, z ${fmt(r.deg[2], 0)}° ` +
    `(${fmt(r.min_deg, 0)}° needed about each).`;
}

// Each motion's axis (body frame, the turn the gravity directions show) and angle, last first.
function motionTable(s) {
  const body = $("motion-table").tBodies[0];
  body.textContent = "";
  const list = s.rotation.motion_list.slice().reverse();
  list.forEach((m, i) => {
    const tr = body.insertRow();
    tr.insertCell().textContent = list.length - i;
    tr.insertCell().textContent = `${fmt(m.t_begin_s, 1)} – ${fmt(m.t_end_s, 1)} s`;
    tr.insertCell().textContent = m.angle_deg > 0
      ? `${fmt(m.axis[0], 2)}, ${fmt(m.axis[1], 2)}, ${fmt(m.axis[2], 2)}` : "–";
    const td = tr.insertCell();
    td.className = "num";
    td.textContent = fmt(m.angle_deg, 1);
  });
}

// ---- the magnetometer: its readings in three projections about their centre, one scale, so
// a well-turned sensor draws three filled ellipses (the hard iron the centre's offset).
function drawMag(s) {
  const m = s.mag, box = $("mag");
  box.hidden = m.samples === 0;
  if (m.samples === 0) return;
  const svg = $("mag-cloud");
  while (svg.childNodes.length > 1) svg.removeChild(svg.lastChild);
  const lo = [0, 1, 2].map((k) => Math.min(...m.points.map((p) => p[k])));
  const hi = [0, 1, 2].map((k) => Math.max(...m.points.map((p) => p[k])));
  const mid = lo.map((l, k) => (l + hi[k]) / 2);
  const half = Math.max(1e-12, ...hi.map((h, k) => (h - lo[k]) / 2));
  [[0, 1, "x–y"], [0, 2, "x–z"], [1, 2, "y–z"]].forEach(([a, b, name], i) => {
    const cx = 55 + i * 110, cy = 58;
    el("rect", { class: "disc", x: cx - 50, y: cy - 50, width: 100, height: 100 }, svg);
    el("text", { x: cx, y: 118, "text-anchor": "middle" }, svg).textContent = name;
    for (const p of m.points)
      el("circle", { class: "pose", cx: cx + ((p[a] - mid[a]) / half) * 46,
        cy: cy - ((p[b] - mid[b]) / half) * 46, r: 1.2 }, svg);
    // The fitted ellipsoid's outline in this projection (computed by the server).
    if (m.ellipsoid) {
      const pts = m.ellipsoid.outlines[i].map((q) =>
        `${(cx + ((q[0] - mid[a]) / half) * 46).toFixed(1)},${(cy - ((q[1] - mid[b]) / half) * 46).toFixed(1)}`);
      el("polygon", { class: "ellipsoid", points: pts.join(" "), "data-projection": name }, svg);
    }
  });
  const e = m.ellipsoid;
  $("mag-text").textContent = `${m.samples} readings (${m.points.length} drawn); centre of ` +
    `their span x ${sig(mid[0])}, y ${sig(mid[1])}, z ${sig(mid[2])}; span ` +
    `${sig(hi[0] - lo[0])} × ${sig(hi[1] - lo[1])} × ${sig(hi[2] - lo[2])} (raw units).`;
  $("mag-fit-text").textContent = e
    ? `Fitted ellipsoid (outlined): centre x ${sig(e.center[0])}, y ${sig(e.center[1])}, ` +
      `z ${sig(e.center[2])} (± ${sig(e.center_sigma[0])}, ${sig(e.center_sigma[1])}, ` +
      `${sig(e.center_sigma[2])}); radii ${sig(e.radii[0])}, ${sig(e.radii[1])}, ` +
      `${sig(e.radii[2])}; RMS off it ${fmt(e.rmse_percent, 2)} % of its radius, over ` +
      `${e.points} readings.`
    : `No ellipsoid fitted yet${m.fit_message ? `: ${m.fit_message}` : "."}`;
}

// ---- the end: the calibration's figures as written to its file.
function figureRow(table, name, values, key) {
  const tr = table.insertRow();
  tr.insertCell().textContent = name;
  values.forEach((v, i) => {
    const td = tr.insertCell();
    td.className = "num";
    td.dataset.figure = `${key}.${i}`;
    td.textContent = sig(v);
  });
}

function drawFinal(s) {
  $("final").hidden = !s.done;
  if (!s.done) return;
  const c = s.calibration;
  const where = c && c.path ? `calibration written to ${c.path}`
    : "calibrated as plumb calibrate would (nothing written)";
  $("final-text").textContent = c ? `${s.replay ? "Replayed" : "Recording ended"} (${s.end}); ${where}.`
    : `Ended (${s.end}); no calibration: ${s.calibration_error || "not calibrated"}.`;
  const box = $("figures");
  box.textContent = "";
  if (c && c.accelerometer) {
    const a = c.accelerometer;
    const p = document.createElement("p");
    p.id = "accel-summary";
    p.textContent = `Accelerometer: ${a.poses} poses, RMSE of |a| − g ${sig(a.rmse_before)} → ` +
      `${sig(a.rmse_after)} ${a.units}.`;
    box.appendChild(p);
    const t = document.createElement("table");
    t.createCaption().textContent = `Accelerometer (input ${a.input_units})`;
    figureRow(t, "bias", a.bias, "accel.bias");
    figureRow(t, "scale", a.scale, "accel.scale");
    figureRow(t, "non-orthogonality", a.nonorthogonality, "accel.nonorthogonality");
    box.appendChild(t);
  }
  if (c && c.gyroscope) {
    const g = c.gyroscope;
    const p = document.createElement("p");
    p.textContent = `Gyroscope: ${g.motions} motions, gravity-prediction error ` +
      `${sig(g.residual_before_deg)}° → ${sig(g.residual_after_deg)}°.`;
    box.appendChild(p);
    const t = document.createElement("table");
    t.createCaption().textContent = "Gyroscope";
    figureRow(t, "bias", g.bias, "gyro.bias");
    g.matrix.forEach((row, i) => figureRow(t, `matrix row ${i}`, row, `gyro.matrix${i}`));
    box.appendChild(t);
  }
  $("report-link").hidden = !s.report;
}

// ---- everything, and the words a screen reader reads.
function render(s) {
  const cov = s.coverage;
  drawSphere(s);
  cellTable(s);
  drawRing(s);
  drawAmp(s);
  drawRotation(s);
  drawMag(s);
  drawFinal(s);
  $("hold-state").textContent = s.hold.state;
  $("hold-text").textContent = holdWords(s);
  $("pose-count").textContent = cov.poses;
  $("pose-needed").textContent = cov.min_poses;
  $("cells-covered").textContent = cov.cells_covered;
  $("cells-needed").textContent = cov.cells_needed;
  const now = cov.current_cell >= 0 ? cov.cells[cov.current_cell].name : "nothing yet";
  const next = s.completion.complete ? "the protocol is complete"
    : !s.hold.still_start_done ? "keep the sensor still on the table"
    : cov.suggested_name ? `turn the sensor so that ${cov.suggested_name} points up`
    : "any new orientation";
  $("coverage-text").textContent = `${cov.cells_covered} of 26 direction cells covered ` +
    `(${cov.cells_needed} needed); ${now} points up now; next: ${next}.`;
  $("fit-text").textContent = fitWords(s);
  $("weak").textContent = s.fit.weak_parameters.length ? s.fit.weak_parameters.join(", ") : "none";
  $("rotation-text").textContent = rotationWords(s);
  motionTable(s);
  const missing = $("missing");
  missing.textContent = "";
  for (const m of s.completion.missing) missing.appendChild(document.createElement("li")).textContent = m;
  if (s.completion.complete) missing.appendChild(document.createElement("li")).textContent = "nothing: complete";
  $("summary").textContent = s.done
    ? (s.replay ? "The log's end." : "Done.") + (s.calibration ? " Calibrated: the figures below." : "")
    : `${holdWords(s)} ${cov.poses} poses, ${cov.cells_covered} cells; next: ${next}.`;
  if (s.replay) {
    const r = $("replay-t");
    $("replay").hidden = false;
    r.max = s.replay.end_s;
    r.step = s.replay.step_s;
    if (document.activeElement !== r) r.value = s.replay.t_s;
    $("replay-t-text").textContent = `${fmt(s.replay.t_s, 1)} s of ${fmt(s.replay.end_s, 1)} s`;
  }
  document.body.dataset.recordedS = s.recorded_s;
  document.body.dataset.rendered = "1";
}

function fetchState(t) {
  const url = t === undefined ? "state" : `state?t=${encodeURIComponent(t)}`;
  return fetch(url, { cache: "no-store" }).then((r) => r.json()).then(render);
}

function start() {
  if (params.has("t")) {
    const t = Number(params.get("t"));
    fetchState(t);
    $("connection").textContent = "replay";
  } else if (params.has("once")) {
    fetchState();
    $("connection").textContent = "one state (no stream)";
  } else {
    // EventSource reconnects by itself when the server restarts or the page is reloaded.
    const es = new EventSource("events");
    es.onopen = () => { $("connection").textContent = "live"; };
    es.onerror = () => { $("connection").textContent = "reconnecting…"; };
    es.onmessage = (e) => {
      const s = JSON.parse(e.data);
      render(s);
      // A replay's stream is its last state; the slider then asks for others.
      if (s.replay) { es.close(); $("connection").textContent = "replay"; }
    };
  }
  $("replay-t").addEventListener("input", (e) => fetchState(Number(e.target.value)));
}

start();
