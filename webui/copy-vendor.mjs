// Copies the built three.js files that the web UI imports from node_modules/three into
// src/spacenav/web/static/vendor/ (committed: nothing is fetched at run time, CI needs no npm).
// Run after `npm ci` in this folder: `npm run vendor`.
import { copyFileSync, mkdirSync, readFileSync, writeFileSync } from "node:fs";
import { createHash } from "node:crypto";
import { dirname, join } from "node:path";
import { fileURLToPath } from "node:url";

const here = dirname(fileURLToPath(import.meta.url));
const src = join(here, "node_modules", "three");
const dest = join(here, "..", "src", "spacenav", "web", "static", "vendor");

// three.module.js imports ./three.core.js; OrbitControls.js imports "three" (an import map
// in index.html resolves it to /static/vendor/three.module.js).
const files = [
  ["build/three.module.js", "three.module.js"],
  ["build/three.core.js", "three.core.js"],
  ["examples/jsm/controls/OrbitControls.js", "OrbitControls.js"],
  ["LICENSE", "LICENSE.three.txt"],
];

const version = JSON.parse(readFileSync(join(src, "package.json"), "utf8")).version;
mkdirSync(dest, { recursive: true });
const lines = [`three ${version} (npm), copied by webui/copy-vendor.mjs`, ""];
for (const [from, to] of files) {
  copyFileSync(join(src, from), join(dest, to));
  const sha = createHash("sha256").update(readFileSync(join(dest, to))).digest("hex");
  lines.push(`${sha}  ${to}  (node_modules/three/${from})`);
  console.log(`copied ${from} -> vendor/${to}`);
}
writeFileSync(join(dest, "VERSION.txt"), lines.join("\n") + "\n");
console.log(`three ${version} -> ${dest}`);
