// The 2D views on <canvas>: relative distance over time (log scale) and the b-plane.

import { colorOf, cssColor, distance as fmtDistance, elapsed, pc as fmtPc } from "./format.js";
import { placeLabels } from "./labels.js";

const FONT = '11px ui-monospace, "DejaVu Sans Mono", monospace';
const AXIS = "#8391ab";
const GRID = "rgba(131,145,171,0.16)";
const TEXT = "#d7deea";
/** Height (px) of one line of FONT, for label boxes. */
const LINE_PX = 13;

/** The text shortened with "…" to fit maxWidth px in the context's font. */
function fitText(ctx, text, maxWidth) {
  if (ctx.measureText(text).width <= maxWidth) return text;
  let cut = text;
  while (cut.length > 1 && ctx.measureText(`${cut}…`).width > maxWidth) cut = cut.slice(0, -1);
  return `${cut}…`;
}

/** Size the canvas backing store to its CSS box (crisp lines); returns [ctx, width, height]. */
function prepare(canvas) {
  const ratio = Math.min(window.devicePixelRatio || 1, 2);
  const w = Math.max(50, Math.floor(canvas.clientWidth));
  const h = Math.max(50, Math.floor(canvas.clientHeight));
  if (canvas.width !== Math.round(w * ratio) || canvas.height !== Math.round(h * ratio)) {
    canvas.width = Math.round(w * ratio);
    canvas.height = Math.round(h * ratio);
  }
  const ctx = canvas.getContext("2d");
  ctx.setTransform(ratio, 0, 0, ratio, 0, 0);
  ctx.clearRect(0, 0, w, h);
  ctx.font = FONT;
  return [ctx, w, h];
}

function message(canvas, text) {
  const [ctx, w, h] = prepare(canvas);
  ctx.fillStyle = AXIS;
  ctx.textAlign = "center";
  ctx.fillText(text, w / 2, h / 2);
}

const SUPERSCRIPT = { "0": "⁰", "1": "¹", "2": "²", "3": "³", "4": "⁴", "5": "⁵", "6": "⁶", "7": "⁷", "8": "⁸", "9": "⁹", "-": "⁻" };

function decadeLabel(exp) {
  if (exp < 0) return `10${String(exp).split("").map((ch) => SUPERSCRIPT[ch]).join("")} m`;
  if (exp < 3) return `${10 ** exp} m`;
  if (exp < 6) return `${10 ** (exp - 3)} km`;
  return `10${String(exp - 3).split("").map((ch) => SUPERSCRIPT[ch]).join("")} km`;
}

/** Merge (t, d) points into a sorted series (the true minima at TCA into the sampled curve). */
function withMinima(times, values, minima) {
  if (!minima.length) return [times, values];
  const pts = times.map((t, i) => [t, values[i]]);
  for (const m of minima) pts.push(m);
  pts.sort((a, b) => a[0] - b[0]);
  return [pts.map((p) => p[0]), pts.map((p) => p[1])];
}

/**
 * Relative distance over time, log scale: nominal dashed, maneuvered solid, one colour per object,
 * TCAs marked (the minima from the conjunction lists), burns and the playback time as vertical lines.
 */
export function drawDistance(canvas, view, currentTime = null) {
  if (!view || !view.distance) {
    message(canvas, "Load a scenario to see the relative distances.");
    return;
  }
  const [ctx, w, h] = prepare(canvas);
  const pad = { l: 56, r: 18, t: 20, b: 20 };
  const pw = w - pad.l - pad.r;
  const ph = h - pad.t - pad.b;
  const times = view.distance.times_s;
  const tmax = view.duration_s || times[times.length - 1] || 1;
  const objects = view.distance.objects || [];
  const names = (view.objects || []).map((o) => o.name);
  const nominalMinima = groupMinima(view.conjunctions_nominal || []);
  const maneuvered = Boolean(view.protected && view.protected.maneuvered_km);
  const planMinima = groupMinima(maneuvered ? view.conjunctions || [] : []);

  let lo = Infinity;
  let hi = 0;
  for (const o of objects) {
    for (const series of [o.nominal_m, o.maneuvered_m]) {
      if (!series) continue;
      for (const d of series) {
        if (d > 0 && Number.isFinite(d)) {
          lo = Math.min(lo, d);
          hi = Math.max(hi, d);
        }
      }
    }
  }
  for (const list of [nominalMinima, planMinima]) {
    for (const pts of list.values()) for (const [, d] of pts) if (d > 0) lo = Math.min(lo, d);
  }
  if (!Number.isFinite(lo) || hi <= 0) {
    message(canvas, "No distances in this view.");
    return;
  }
  const e0 = Math.floor(Math.log10(Math.max(lo, 0.1)));
  const e1 = Math.ceil(Math.log10(hi));
  const x = (t) => pad.l + (t / tmax) * pw;
  const y = (d) => pad.t + ph - ((Math.log10(Math.max(d, 10 ** e0)) - e0) / Math.max(1, e1 - e0)) * ph;

  // grid and axes
  ctx.strokeStyle = GRID;
  ctx.fillStyle = AXIS;
  ctx.lineWidth = 1;
  ctx.textAlign = "right";
  ctx.textBaseline = "middle";
  const step = e1 - e0 > 8 ? 2 : 1;
  for (let e = e0; e <= e1; e += step) {
    const yy = Math.round(y(10 ** e)) + 0.5;
    ctx.beginPath();
    ctx.moveTo(pad.l, yy);
    ctx.lineTo(pad.l + pw, yy);
    ctx.stroke();
    ctx.fillText(decadeLabel(e), pad.l - 5, yy);
  }
  ctx.textAlign = "center";
  ctx.textBaseline = "top";
  const hours = tmax / 3600;
  const tick = hours > 48 ? 12 : hours > 12 ? 3 : hours > 4 ? 1 : 0.5;
  for (let hh = 0; hh <= hours + 1e-9; hh += tick) {
    const xx = Math.round(x(hh * 3600)) + 0.5;
    ctx.beginPath();
    ctx.moveTo(xx, pad.t);
    ctx.lineTo(xx, pad.t + ph);
    ctx.stroke();
    ctx.fillText(`${hh.toFixed(tick < 1 ? 1 : 0)} h`, xx, pad.t + ph + 5);
  }
  ctx.strokeStyle = AXIS;
  ctx.strokeRect(pad.l + 0.5, pad.t + 0.5, pw, ph);

  // threshold-free reference: the screening gate is not in the view; mark burns
  for (const b of view.burns || []) {
    const xx = x(b.t_s);
    ctx.strokeStyle = "rgba(255,235,59,0.8)";
    ctx.setLineDash([2, 3]);
    ctx.beginPath();
    ctx.moveTo(xx, pad.t);
    ctx.lineTo(xx, pad.t + ph);
    ctx.stroke();
    ctx.setLineDash([]);
    ctx.fillStyle = "#ffeb3b";
    ctx.textAlign = "left";
    ctx.fillText("burn", xx + 3, pad.t + 2);
  }

  ctx.save();
  ctx.beginPath();
  ctx.rect(pad.l, pad.t, pw, ph);
  ctx.clip();
  objects.forEach((o) => {
    const k = Math.max(0, names.indexOf(o.name));
    const color = cssColor(colorOf(k));
    const draw = (series, minima, dashed, alpha) => {
      const [ts, ds] = withMinima(times, series, minima || []);
      ctx.strokeStyle = color;
      ctx.globalAlpha = alpha;
      ctx.lineWidth = dashed ? 1 : 1.6;
      ctx.setLineDash(dashed ? [5, 4] : []);
      ctx.beginPath();
      ts.forEach((t, i) => {
        const px = x(t);
        const py = y(ds[i]);
        if (i === 0) ctx.moveTo(px, py);
        else ctx.lineTo(px, py);
      });
      ctx.stroke();
      ctx.setLineDash([]);
      ctx.globalAlpha = 1;
    };
    draw(o.nominal_m, nominalMinima.get(o.name), maneuvered, maneuvered ? 0.6 : 0.95);
    if (maneuvered && o.maneuvered_m) draw(o.maneuvered_m, planMinima.get(o.name), false, 1);
  });
  ctx.restore();

  // TCA markers: nominal (hollow, red when dangerous) and the plan's (filled)
  const threshold = view.threshold_pc;
  const mark = (c, filled) => {
    const px = x(c.tca_s);
    const py = y(c.miss_m);
    const danger = c.pc > threshold;
    ctx.strokeStyle = danger ? "#ff3b30" : "#3fdc6a";
    ctx.fillStyle = ctx.strokeStyle;
    ctx.lineWidth = 1.5;
    ctx.beginPath();
    ctx.arc(px, py, 4, 0, 2 * Math.PI);
    if (filled) ctx.fill();
    else ctx.stroke();
  };
  for (const c of view.conjunctions_nominal || []) mark(c, !maneuvered);
  if (maneuvered) for (const c of view.conjunctions || []) mark(c, true);

  if (currentTime !== null) {
    const xx = Math.round(x(currentTime)) + 0.5;
    ctx.strokeStyle = "rgba(255,255,255,0.7)";
    ctx.beginPath();
    ctx.moveTo(xx, pad.t);
    ctx.lineTo(xx, pad.t + ph);
    ctx.stroke();
  }

  // legend (object colours)
  ctx.textAlign = "left";
  ctx.textBaseline = "middle";
  let lx = pad.l + 4;
  const ly = 9;
  objects.forEach((o) => {
    const k = Math.max(0, names.indexOf(o.name));
    if (lx + ctx.measureText(o.name).width + 13 > w - pad.r) return;
    ctx.fillStyle = cssColor(colorOf(k));
    ctx.fillRect(lx, ly - 1, 10, 3);
    ctx.fillStyle = TEXT;
    ctx.fillText(o.name, lx + 13, ly);
    lx += ctx.measureText(o.name).width + 24;
  });
}

function groupMinima(conjunctions) {
  const map = new Map();
  for (const c of conjunctions) {
    if (!map.has(c.object)) map.set(c.object, []);
    map.get(c.object).push([c.tca_s, c.miss_m]);
  }
  return map;
}

/** Eigen-decomposition of a symmetric 2x2 matrix: [l1, l2, angle of the l1 axis]. */
function eig2(cov) {
  const a = cov[0][0];
  const b = cov[0][1];
  const c = cov[1][1];
  const tr = (a + c) / 2;
  const det = Math.sqrt(Math.max(0, ((a - c) / 2) ** 2 + b * b));
  const l1 = tr + det;
  const l2 = Math.max(0, tr - det);
  const angle = 0.5 * Math.atan2(2 * b, a - c);
  return [l1, l2, angle];
}

function niceLength(x) {
  const e = 10 ** Math.floor(Math.log10(x));
  for (const m of [5, 2, 1]) if (m * e <= x) return m * e;
  return e;
}

/**
 * The b-plane (encounter plane) of one conjunction: 1/2/3-sigma ellipses of the combined covariance,
 * the hard-body disc at the origin, the miss point before (and after, from the plan's conjunction
 * with the same object), and a scale bar.
 * @param before conjunction of the view without maneuver (with b_plane)
 * @param after the same object's conjunction with the plan (or null)
 * @param {boolean} planSelected whether a maneuver plan is shown
 */
export function drawBPlane(canvas, before, after, threshold, planSelected) {
  if (!before) {
    message(canvas, "Select a conjunction in a table.");
    return;
  }
  if (!before.b_plane) {
    message(canvas, `${before.object}: no encounter-plane data (kind ${before.kind}).`);
    return;
  }
  const [ctx, w, h] = prepare(canvas);
  const bp = before.b_plane;
  const [l1, l2, angle] = eig2(bp.cov_m2);
  const s1 = Math.sqrt(l1);
  const s2 = Math.sqrt(l2);
  const pts = [bp.miss_m];
  const afterBp = after && after.b_plane ? after.b_plane : null;
  if (afterBp) pts.push(afterBp.miss_m);
  // extent: the 3-sigma ellipse around the miss point, both miss points and the HBR, with a margin
  const [mx0, my0] = bp.miss_m;
  let ex = Math.max(Math.abs(mx0) + 3 * Math.sqrt(Math.max(0, bp.cov_m2[0][0])), bp.hbr_m * 2);
  let ey = Math.max(Math.abs(my0) + 3 * Math.sqrt(Math.max(0, bp.cov_m2[1][1])), bp.hbr_m * 2);
  for (const p of pts) {
    ex = Math.max(ex, Math.abs(p[0]));
    ey = Math.max(ey, Math.abs(p[1]));
  }
  ex *= 1.12;
  ey *= 1.12;
  const pad = 16;
  const scale = Math.min((w - 2 * pad) / (2 * ex), (h - 2 * pad) / (2 * ey)); // px per m
  const cx = w / 2;
  const cy = h / 2;
  const X = (m) => cx + m * scale;
  const Y = (m) => cy - m * scale;

  // axes
  ctx.strokeStyle = GRID;
  ctx.lineWidth = 1;
  ctx.beginPath();
  ctx.moveTo(pad, cy + 0.5);
  ctx.lineTo(w - pad, cy + 0.5);
  ctx.moveTo(cx + 0.5, pad);
  ctx.lineTo(cx + 0.5, h - pad);
  ctx.stroke();

  // covariance ellipses centred on the miss point (the other object's position relative to ours)
  const [mx, my] = bp.miss_m;
  const labels = []; // {text, color, x, y}: placed after everything is drawn, without overlaps
  [3, 2, 1].forEach((k) => {
    ctx.strokeStyle = `rgba(79,195,247,${0.35 + 0.2 * (3 - k)})`;
    ctx.fillStyle = `rgba(79,195,247,${0.05 + 0.04 * (3 - k)})`;
    ctx.lineWidth = 1.2;
    ctx.beginPath();
    ctx.ellipse(X(mx), Y(my), Math.max(0.5, k * s1 * scale), Math.max(0.5, k * s2 * scale), -angle, 0, 2 * Math.PI);
    ctx.fill();
    ctx.stroke();
  });

  // hard-body disc at the origin (drawn at least 3 px so it stays visible)
  const hbrPx = Math.max(3, bp.hbr_m * scale);
  ctx.fillStyle = "rgba(255,59,48,0.55)";
  ctx.strokeStyle = "#ff3b30";
  ctx.beginPath();
  ctx.arc(cx, cy, hbrPx, 0, 2 * Math.PI);
  ctx.fill();
  ctx.stroke();

  const marks = []; // boxes of the drawn points: no label covers them
  const point = (p, color) => {
    ctx.fillStyle = color;
    ctx.strokeStyle = "#000";
    ctx.beginPath();
    ctx.arc(X(p[0]), Y(p[1]), 5, 0, 2 * Math.PI);
    ctx.fill();
    ctx.stroke();
    marks.push({ x: X(p[0]) - 5, y: Y(p[1]) - 5, w: 10, h: 10 });
  };
  const legend = [];
  const beforeColor = before.pc > threshold ? "#ff3b30" : "#3fdc6a";
  let afterColor = null;
  if (afterBp) {
    ctx.strokeStyle = "rgba(255,255,255,0.5)";
    ctx.setLineDash([3, 3]);
    ctx.beginPath();
    ctx.moveTo(X(bp.miss_m[0]), Y(bp.miss_m[1]));
    ctx.lineTo(X(afterBp.miss_m[0]), Y(afterBp.miss_m[1]));
    ctx.stroke();
    ctx.setLineDash([]);
  }
  point(bp.miss_m, beforeColor);
  legend.push([beforeColor, `before: miss ${fmtDistance(Math.hypot(...bp.miss_m))}, Pc ${fmtPc(before.pc)}`]);
  if (afterBp) {
    afterColor = after.pc > threshold ? "#ff3b30" : "#00e5ff";
    point(afterBp.miss_m, afterColor);
    legend.push([afterColor, `after: miss ${fmtDistance(Math.hypot(...afterBp.miss_m))}, Pc ${fmtPc(after.pc)}`]);
  } else if (planSelected) {
    legend.push(["#7ee787", after ? `after: ${after.kind} approach, no b-plane` : "after: no approach within the gate"]);
  }
  legend.push(["#4fc3f7", `σ ${fmtDistance(s1)} × ${fmtDistance(s2)} (1/2/3σ)`]);

  // labels, most important first: the miss points, the HBR, the sigma levels, the axes
  labels.push({ text: "before", color: beforeColor, x: X(bp.miss_m[0]), y: Y(bp.miss_m[1]) });
  if (afterBp) labels.push({ text: "after", color: afterColor, x: X(afterBp.miss_m[0]), y: Y(afterBp.miss_m[1]) });
  labels.push({ text: `HBR ${fmtDistance(bp.hbr_m)}`, color: "#ff7b72", x: cx - hbrPx * 0.7, y: cy + hbrPx * 0.7 });
  [1, 2, 3].forEach((k) => {
    labels.push({ text: `${k}σ`, color: "rgba(79,195,247,0.9)",
      x: X(mx) + k * s1 * scale * Math.cos(angle), y: Y(my) - k * s1 * scale * Math.sin(angle) });
  });
  labels.push({ text: "x (radial) →", color: AXIS, x: w - pad, y: cy });
  labels.push({ text: "↑ y", color: AXIS, x: cx, y: pad });

  // fixed boxes: the legend (top left, cut to the canvas width) and the scale bar (bottom left)
  ctx.textAlign = "left";
  ctx.textBaseline = "top";
  const fixed = [];
  legend.forEach(([color, text], i) => {
    const shown = fitText(ctx, text, w - 26);
    const box = { x: 4, y: 3 + 14 * i, w: ctx.measureText(shown).width + 18, h: 14 };
    ctx.fillStyle = "rgba(18,24,38,0.75)";
    ctx.fillRect(box.x, box.y, box.w, box.h);
    ctx.fillStyle = color;
    ctx.beginPath();
    ctx.arc(10, 10 + 14 * i, 3.5, 0, 2 * Math.PI);
    ctx.fill();
    ctx.fillText(shown, 18, 4 + 14 * i);
    fixed.push({ ...box, text: shown });
  });
  const bar = niceLength((w - 2 * pad) / 5 / scale);
  const bx = 14;
  const by = h - 14;
  ctx.strokeStyle = TEXT;
  ctx.lineWidth = 2;
  ctx.beginPath();
  ctx.moveTo(bx, by);
  ctx.lineTo(bx + bar * scale, by);
  ctx.moveTo(bx, by - 4);
  ctx.lineTo(bx, by + 4);
  ctx.moveTo(bx + bar * scale, by - 4);
  ctx.lineTo(bx + bar * scale, by + 4);
  ctx.stroke();
  const barText = fmtDistance(bar);
  ctx.fillStyle = TEXT;
  ctx.fillText(barText, bx, by - 5 - LINE_PX);
  fixed.push({ x: bx - 1, y: by - 5 - LINE_PX, w: Math.max(bar * scale, ctx.measureText(barText).width) + 2,
    h: LINE_PX + 10, text: barText });

  const items = labels.map((l) => ({ ...l, w: ctx.measureText(l.text).width + 2, h: LINE_PX }));
  const boxes = placeLabels(items, w, h, [...fixed, ...marks]);
  const drawn = [...fixed];
  items.forEach((item, k) => {
    const box = boxes[k];
    if (!box) return; // no room without covering another label: left out
    ctx.fillStyle = item.color;
    ctx.fillText(item.text, box.x + 1, box.y);
    drawn.push({ ...box, text: item.text });
  });
  // where every label went (CSS px of the canvas box), for the end-to-end test
  canvas.dataset.labels = JSON.stringify(drawn.map((b) => ({
    text: b.text, x: Math.round(b.x * 10) / 10, y: Math.round(b.y * 10) / 10, w: Math.round(b.w * 10) / 10,
    h: Math.round(b.h * 10) / 10,
  })));
}

export { elapsed };
