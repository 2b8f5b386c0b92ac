// Formatting and DOM helpers. All text goes into the DOM through textContent (never innerHTML).

const MJD2000_ORIGIN_MS = Date.UTC(2000, 0, 1); // MJD2000 = days since 2000-01-01 00:00 UTC

/** UTC date of an MJD2000 epoch, "YYYY-MM-DD hh:mm:ss" (every day 86,400 s, as the engine). */
export function utc(mjd2000, withDate = true) {
  if (mjd2000 === null || mjd2000 === undefined || !Number.isFinite(mjd2000)) return "—";
  const iso = new Date(MJD2000_ORIGIN_MS + mjd2000 * 86400000).toISOString(); // ...T..:..:..sssZ
  const text = iso.slice(0, 19).replace("T", " ");
  return withDate ? text : text.slice(11);
}

/** Elapsed seconds as T+hh:mm:ss. */
export function elapsed(seconds) {
  const s = Math.max(0, Math.round(seconds));
  const h = Math.floor(s / 3600);
  const m = Math.floor((s % 3600) / 60);
  const r = s % 60;
  return `T+${String(h).padStart(2, "0")}:${String(m).padStart(2, "0")}:${String(r).padStart(2, "0")}`;
}

/** A probability in scientific notation, e.g. 5.02e-3; "0" for zero. */
export function pc(value) {
  if (value === null || value === undefined || !Number.isFinite(value)) return "—";
  if (value === 0) return "0";
  return value.toExponential(2).replace("e-", "e−").replace("e+", "e");
}

/** A number with a fixed number of decimals and thin thousands separators. */
export function num(value, digits = 1) {
  if (value === null || value === undefined || !Number.isFinite(value)) return "—";
  return value.toLocaleString("en-US", { minimumFractionDigits: digits, maximumFractionDigits: digits });
}

/** A small or large value in a compact form (deviations, reward). */
export function compact(value) {
  if (value === null || value === undefined || !Number.isFinite(value)) return "—";
  const a = Math.abs(value);
  if (a === 0) return "0";
  if (a >= 1e5 || a < 1e-3) return value.toExponential(2);
  return value.toPrecision(4).replace(/\.?0+$/, "");
}

/** A distance in m as "12.3 m" / "4.56 km" / "12,345 km". */
export function distance(meters) {
  if (!Number.isFinite(meters)) return "—";
  if (meters < 10) return `${meters.toFixed(2)} m`;
  if (meters < 1000) return `${meters.toFixed(0)} m`;
  if (meters < 1e5) return `${(meters / 1000).toPrecision(3)} km`;
  return `${num(meters / 1000, 0)} km`;
}

/** "green" / "amber" / "red" for a Pc against the threshold (amber: within a factor 10 below it). */
export function pcLevel(value, threshold) {
  if (!Number.isFinite(value) || !Number.isFinite(threshold)) return "green";
  if (value > threshold) return "red";
  if (value > threshold / 10) return "amber";
  return "green";
}

/** Build an element: el("td", {class: "num", dataset: {x: 1}}, "text", child, ...). */
export function el(tag, attrs = {}, ...children) {
  const node = document.createElement(tag);
  for (const [key, value] of Object.entries(attrs || {})) {
    if (value === null || value === undefined || value === false) continue;
    if (key === "class") node.className = value;
    else if (key === "dataset") Object.assign(node.dataset, value);
    else if (key === "text") node.textContent = value;
    else if (key.startsWith("on") && typeof value === "function") node.addEventListener(key.slice(2), value);
    else node.setAttribute(key, value === true ? "" : String(value));
  }
  for (const child of children.flat()) {
    if (child === null || child === undefined || child === false) continue;
    node.append(child instanceof Node ? child : document.createTextNode(String(child)));
  }
  return node;
}

/** Remove every child of a node. */
export function clear(node) {
  while (node.firstChild) node.removeChild(node.firstChild);
  return node;
}

/** Distinct, readable colours for the objects (hex numbers). */
export const OBJECT_COLORS = [
  0xff9e40, 0xb388ff, 0x4dd0e1, 0xffd54f, 0xf06292, 0x81c784, 0x90caf9, 0xff8a65, 0xce93d8, 0xaed581,
  0x4db6ac, 0xfff176, 0x9fa8da, 0xffab91, 0x80deea, 0xe6ee9c,
];

export function colorOf(index) {
  return OBJECT_COLORS[index % OBJECT_COLORS.length];
}

export function cssColor(hex) {
  return `#${hex.toString(16).padStart(6, "0")}`;
}
