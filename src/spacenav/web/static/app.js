// SpaceNav single-page UI: load a situation, inspect its conjunctions in 3D and 2D, run agents
// as background jobs, compare candidate plans and export one. Talks to the REST API under /api.

import { Scene3D } from "./scene3d.js";
import { drawBPlane, drawDistance } from "./plots.js";
import { clear, compact, el, num, pc as fmtPc, pcLevel, utc } from "./format.js";

const $ = (id) => document.getElementById(id);
const POLL_MS = 400;

const state = {
  name: null, // situation name
  situation: null, // key of the situation's content (runs and plans are matched by it)
  scenario: null, // native scenario dict
  threshold: 1e-4,
  baseline: null, // {id, outcome, view}
  runs: new Map(), // run id -> summary row of /api/runs (candidate plans)
  details: new Map(), // run id -> full run (plan, outcome, outcomeWithoutManeuver, view)
  jobs: new Map(), // job id -> last job status
  selected: null, // "baseline" or a run id
  conj: null, // {object, tca_mjd2000} of the conjunction shown in the b-plane
  cdm: [], // for a CDM upload: each CDM's assessment (our Pc beside the CDM's), as `spacenav cdm`
  catalog: null, // {file, summary}: the TLE/OMM catalog plans are re-screened against
  sort: { "before-table": { key: "pc", descending: true }, "after-table": { key: "pc", descending: true } },
  playing: false,
  lastFrame: null,
};

let scene = null;
/** Job statuses that come with a plan: "unmitigated" is a plan that leaves the total Pc above the threshold. */
const FINISHED = ["done", "unmitigated"];

// ------------------------------------------------------------------ API

class ApiError extends Error {}

/** Where the page keeps the server's access token (for this tab only: sessionStorage). */
const TOKEN_KEY = "spacenav-token";

/** `headers` with the access token, when one was given: `Authorization: Bearer <token>`. */
function withToken(headers = {}) {
  const token = sessionStorage.getItem(TOKEN_KEY);
  return token ? { ...headers, Authorization: `Bearer ${token}` } : headers;
}

/** A 401 answer: the server was started with a token; show the field that asks for it. */
function askForToken() {
  $("token-form").hidden = false;
  $("token-input").focus();
}

/** The token field: keep the token for this tab and start again with it. */
function setupTokenForm() {
  $("token-form").addEventListener("submit", (event) => {
    event.preventDefault();
    const token = $("token-input").value.trim();
    if (!token) return;
    sessionStorage.setItem(TOKEN_KEY, token);
    window.location.reload();
  });
}

function detailText(detail) {
  if (typeof detail === "string") return detail;
  if (Array.isArray(detail)) {
    return detail.map((d) => (d && d.msg ? `${(d.loc || []).join(".")}: ${d.msg}` : JSON.stringify(d))).join("; ");
  }
  return JSON.stringify(detail);
}

async function api(path, options = {}) {
  const init = { ...options, headers: withToken(options.headers) };
  if (init.json !== undefined) {
    init.method = init.method || "POST";
    init.headers = { "Content-Type": "application/json", ...(init.headers || {}) };
    init.body = JSON.stringify(init.json);
    delete init.json;
  }
  let response;
  try {
    response = await fetch(path, init);
  } catch (err) {
    throw new ApiError(`${path}: the server did not answer (${err.message})`);
  }
  const text = await response.text();
  let data = null;
  try {
    data = text ? JSON.parse(text) : null;
  } catch {
    data = null;
  }
  if (!response.ok) {
    if (response.status === 401) askForToken();
    const detail = data && data.detail !== undefined ? detailText(data.detail) : text || response.statusText;
    throw new ApiError(`${detail} (HTTP ${response.status})`);
  }
  return data;
}

/** The error bar (level "error": an input the server refused) or the notes bar ("warn"). It never
 *  looks like the alert banner: that one is about the situation, this one about what was given. */
function showError(message, level = "error") {
  $("error-label").textContent = level === "error" ? "Input error" : "Note";
  $("error-text").textContent = message;
  $("error-banner").className = `banner ${level}`;
  $("error-banner").hidden = false;
}

function clearError() {
  $("error-banner").hidden = true;
  $("error-text").textContent = "";
}

async function busy(label, work) {
  const indicator = $("busy");
  indicator.textContent = `${label}…`;
  indicator.hidden = false;
  clearError();
  try {
    return await work();
  } catch (err) {
    showError(err.message || String(err));
    return undefined;
  } finally {
    indicator.hidden = true;
  }
}

// ------------------------------------------------------------------ loading

async function init() {
  setupTokenForm();
  $("error-close").addEventListener("click", clearError);
  $("load-example").addEventListener("click", loadExample);
  $("upload-button").addEventListener("click", uploadFiles);
  $("upload-input").addEventListener("change", () => { if ($("upload-input").files.length) uploadFiles(); });
  $("generate").addEventListener("click", generate);
  $("run-agent").addEventListener("click", runAgent);
  $("catalog-input").addEventListener("change", () => {
    const file = $("catalog-input").files[0];
    if (file) readCatalog(file, "/api/catalog");
  });
  $("duplicates-select").addEventListener("change", () => {
    if (state.catalog) readCatalog(state.catalog.file, "/api/catalog");
  });
  for (const id of ["before-table", "after-table"]) {
    for (const th of $(id).tHead.querySelectorAll("th[data-sort]")) {
      th.addEventListener("click", () => sortTable(id, th.dataset.sort));
    }
  }

  try {
    scene = new Scene3D($("canvas3d"), {
      container: $("view3d"), labels: $("labels3d"), alert: $("tca-alert"), legend: $("legend3d"),
    });
    scene.onTime = onPlaybackTime;
  } catch (err) {
    $("webgl-error").hidden = false;
    $("webgl-error").textContent = `The 3D view could not start: ${err.message}`;
    scene = null;
  }
  setupPlayback();
  new ResizeObserver(() => draw2D()).observe($("views2d"));

  await busy("loading", async () => {
    const [examples, agents] = await Promise.all([api("/api/examples"), api("/api/agents")]);
    const select = $("example-select");
    clear(select);
    for (const ex of examples.examples || []) {
      select.append(el("option", { value: ex.name, text: ex.title || ex.name, title: ex.name }));
    }
    if ([...select.options].some((o) => o.value === "five_debris")) select.value = "five_debris";
    const agentSelect = $("agent-select");
    clear(agentSelect);
    for (const name of agents.agents || []) agentSelect.append(el("option", { value: name, text: name }));
    if (agents.default) agentSelect.value = agents.default;
  });
  renderPlans();
  draw2D();
  document.body.dataset.ready = "true";
}

async function loadExample() {
  const name = $("example-select").value;
  if (!name) return;
  await busy(`loading ${name}`, async () => {
    const data = await api(`/api/examples/${encodeURIComponent(name)}`);
    await openScenario(data.scenario, data.name || name);
  });
}

async function uploadFiles() {
  const files = $("upload-input").files;
  if (!files || !files.length) {
    showError("Choose one or more files first (a TOML, JSON or .env scenario, or CDMs).");
    return;
  }
  const hbr = $("hbr-input");
  hbr.classList.remove("needed");
  await busy("reading files", async () => {
    const form = new FormData();
    for (const file of files) form.append("file", file, file.name);
    if (hbr.value.trim()) form.append("hbr_m", hbr.value.trim());
    form.append("duplicates", $("duplicates-select").value);
    let data;
    try {
      data = await api("/api/scenario", { method: "POST", body: form });
    } catch (err) {
      if (/hard-body radius/.test(err.message)) { // a CDM without one: the HBR field gives it
        hbr.classList.add("needed");
        hbr.focus();
        throw new ApiError(`${err.message} — enter it in the HBR field and upload again`);
      }
      throw err;
    }
    if (data.kind === "catalog") {
      setCatalog(files[0], data.catalog);
      showError(`${data.name} is a TLE set (${data.catalog.objects} objects): kept as the catalog plans are `
        + "re-screened against (Plan settings).", "warn");
      return;
    }
    await openScenario(data.scenario, data.name, data.cdm || []);
    if (data.warnings && data.warnings.length) showError(`Read with notes: ${data.warnings.join("; ")}`, "warn");
  });
}

/** Read a catalog file on the server (its summary, or the reader's message) and keep it for re-screening. */
async function readCatalog(file, endpoint) {
  await busy(`reading ${file.name}`, async () => {
    const form = new FormData();
    form.append("file", file, file.name);
    form.append("duplicates", $("duplicates-select").value);
    try {
      setCatalog(file, await api(endpoint, { method: "POST", body: form }));
    } catch (err) {
      setCatalog(null, null);
      throw err;
    }
  });
}

function setCatalog(file, summary) {
  state.catalog = file ? { file, summary } : null;
  const status = $("catalog-status");
  clear(status);
  if (!state.catalog) {
    status.textContent = "No catalog: plans are not re-screened.";
    delete status.dataset.objects;
    return;
  }
  status.dataset.objects = String(summary.objects);
  status.append(`Re-screen against ${summary.file}: ${summary.objects} object${summary.objects === 1 ? "" : "s"}, `
    + `epochs ${summary.first_epoch_utc} … ${summary.last_epoch_utc} (duplicates: ${summary.duplicates}) `,
  el("button", { type: "button", class: "link", text: "remove", onclick: () => setCatalog(null, null) }));
  $("agent-settings").open = true;
}

async function generate() {
  const seed = Number.parseInt($("gen-seed").value, 10);
  const objects = Number.parseInt($("gen-objects").value, 10);
  await busy("generating", async () => {
    const data = await api("/api/generate", { json: { seed, objects } });
    await openScenario(data.scenario, data.name || (data.scenario && data.scenario.name));
  });
}

/** Simulate the situation without maneuver and show it (`cdm`: the CDMs' assessments of a CDM upload). */
async function openScenario(scenario, name, cdm = []) {
  const result = await api("/api/simulate", { json: { scenario } });
  state.scenario = scenario;
  state.name = result.name || name || scenario.name || "scenario";
  state.situation = result.situation; // the key of this situation's content: plans are matched by it, never by name
  state.threshold = thresholdOf(result.view, scenario);
  state.baseline = { id: result.run_id, outcome: result.outcome, outcomeWithoutManeuver: result.outcome_without_maneuver || result.outcome, view: result.view, warnings: result.warnings || [] };
  state.runs = new Map();
  state.details = new Map();
  state.selected = "baseline";
  state.cdm = cdm;
  const first = mostDangerous(state.baseline.outcome.conjunctions);
  state.conj = first ? { object: first.object, tca_mjd2000: first.tca_mjd2000 } : null;
  $("run-agent").disabled = false;
  document.body.dataset.scenario = state.name;
  document.body.dataset.situation = state.situation || "";
  renderSummary();
  if (scene) {
    scene.setView(result.view, { refit: true });
    setTime(0);
  }
  renderAll();
  await refreshRuns();
}

function thresholdOf(view, scenario) {
  if (view && Number.isFinite(view.threshold_pc)) return view.threshold_pc;
  const t = scenario && scenario.requirements && scenario.requirements.thresholds;
  return t && Number.isFinite(t.pc) ? t.pc : 1e-4;
}

function mostDangerous(conjunctions) {
  let best = null;
  for (const c of conjunctions || []) if (!best || c.pc > best.pc) best = c;
  return best;
}

/** The finished optimizations made for this situation (its content's key, not its name), from the run store. */
async function refreshRuns() {
  if (!state.situation) return;
  const situation = state.situation;
  const data = await api(`/api/runs?situation=${encodeURIComponent(situation)}`);
  if (situation !== state.situation) return;
  for (const run of data.runs || []) {
    if (run.situation !== situation) continue;
    const isPlan = run.kind ? run.kind !== "simulate" : Boolean(run.agent);
    if (!isPlan || (run.status && !FINISHED.includes(run.status))) continue;
    if (run.id === (state.baseline && state.baseline.id)) continue;
    state.runs.set(run.id, run);
  }
  renderPlans();
}

// ------------------------------------------------------------------ agents and jobs

async function runAgent() {
  if (!state.scenario) return;
  const agent = $("agent-select").value;
  const seed = Number.parseInt($("seed-input").value, 10) || 0;
  const objective = $("objective-select").value;
  const pcText = $("pc-max-input").value.trim();
  const maneuversText = $("maneuvers-input").value.trim();
  const body = { scenario: state.scenario, agent, seed, objective, return_impulse: $("return-input").checked };
  if (pcText) body.pc_max = Number.isFinite(Number(pcText)) ? Number(pcText) : pcText; // the server names a bad value
  if (maneuversText) body.maneuvers = Number.isInteger(Number(maneuversText)) ? Number(maneuversText) : maneuversText;
  const earliest = $("earliest-input").value.trim();
  if (earliest) body.earliest = earliest;
  await busy(`starting ${agent}`, async () => {
    const data = await api("/api/optimize", state.catalog ? { method: "POST", body: optimizeForm(body) } : { json: body });
    const job = { id: data.id, status: "queued", agent, seed, name: state.name, situation: data.situation, progress: null };
    state.jobs.set(job.id, job);
    renderJobs();
    pollJob(job.id);
  });
}

/** The optimize request as multipart: the scenario as a JSON file beside the catalog to re-screen against. */
function optimizeForm(body) {
  const form = new FormData();
  const { scenario, ...settings } = body;
  const stem = String(state.name || "scenario").replace(/[^A-Za-z0-9_.-]+/g, "_");
  form.append("file", new Blob([JSON.stringify(scenario)], { type: "application/json" }), `${stem}.json`);
  form.append("catalog", state.catalog.file, state.catalog.file.name);
  for (const [key, value] of Object.entries(settings)) form.append(key, String(value));
  form.append("duplicates", $("duplicates-select").value);
  form.append("rescreen_km", $("rescreen-km-input").value.trim() || "10");
  return form;
}

async function pollJob(id) {
  let job;
  try {
    job = await api(`/api/jobs/${encodeURIComponent(id)}`);
  } catch (err) {
    const old = state.jobs.get(id);
    state.jobs.set(id, { ...old, status: "failed", error: err.message });
    renderJobs();
    return;
  }
  state.jobs.set(id, { ...state.jobs.get(id), ...job });
  renderJobs();
  if (FINISHED.includes(job.status)) {
    const runId = job.run_id || job.id;
    if (job.situation && job.situation === state.situation) {
      if (job.outcome && job.view) {
        state.details.set(runId, {
          id: runId, agent: job.agent, status: job.status, plan: job.plan, outcome: job.outcome, outcomeWithoutManeuver: job.outcome_without_maneuver,
          view: job.view, message: job.message, verdict: job.verdict, rescreen: job.rescreen,
        });
      }
      try {
        await refreshRuns();
      } catch (err) {
        showError(err.message);
      }
      if (!state.runs.has(runId) && job.outcome) {
        state.runs.set(runId, {
          id: runId, kind: "optimize", name: job.name, situation: job.situation, agent: job.agent, status: job.status,
          total_pc: job.outcome.total_pc, fuel_mps: job.outcome.fuel_mps, reward: job.outcome.reward,
        });
        renderPlans();
      }
    }
    return;
  }
  if (job.status === "failed") return;
  setTimeout(() => pollJob(id), POLL_MS);
}

function renderJobs() {
  const list = clear($("jobs-list"));
  for (const job of [...state.jobs.values()].reverse()) {
    const p = job.progress || {};
    const running = job.status === "running" || job.status === "queued";
    const bar = el("progress", { max: 1 });
    if (!running) bar.value = 1; // indeterminate while running: the agents do not announce a total
    const parts = [];
    if (p.iteration !== undefined && p.iteration !== null) parts.push(`it ${p.iteration}`);
    if (p.evaluations) parts.push(`${p.evaluations} plans`);
    if (Number.isFinite(p.best_reward)) parts.push(`best reward ${compact(p.best_reward)}`);
    if (FINISHED.includes(job.status) && Number.isFinite(job.wall_s)) parts.push(`${job.wall_s.toFixed(1)} s`);
    list.append(el("li", { dataset: { status: job.status, jobId: job.id } },
      el("div", { class: "head" },
        el("span", { text: `${job.agent} · seed ${job.seed}` }),
        el("span", { class: "status", text: job.status })),
      bar,
      el("div", { class: "detail", text: `${job.name || ""}${parts.length ? " — " : ""}${parts.join(", ")}` }),
      job.message ? el("div", { class: "detail", text: job.message }) : null,
      job.error ? el("div", { class: "detail error", text: job.error }) : null));
  }
}

// ------------------------------------------------------------------ candidate plans

function renderPlans() {
  const list = clear($("plans-list"));
  if (!state.baseline) {
    list.append(el("li", { class: "empty", text: "Load a scenario first." }));
    return;
  }
  const base = state.baseline.outcome;
  list.append(planItem("baseline", "no maneuver (baseline)", base.total_pc, base.fuel_mps, base.reward, null));
  const runs = [...state.runs.values()].sort((a, b) => String(a.created || "").localeCompare(String(b.created || "")));
  for (const run of runs) {
    const label = `${run.agent || run.kind}${run.seed !== undefined && run.seed !== null ? ` · seed ${run.seed}` : ""}`;
    list.append(planItem(run.id, label, run.total_pc, run.fuel_mps, run.reward, run.id, run.status));
  }
}

function planItem(key, label, totalPc, fuel, reward, runId, status = null) {
  const level = pcLevel(totalPc, state.threshold);
  const li = el("li", {
    class: state.selected === key ? "selected" : "",
    dataset: { runId: key, level, totalPc: String(totalPc), status: status || "" },
    "aria-selected": state.selected === key ? "true" : "false",
    onclick: () => selectPlan(key),
  },
  el("div", { class: "title" },
    el("span", { text: label }),
    status === "unmitigated" ? el("span", { class: "badge danger", text: "not mitigated" }) : null,
    el("span", { class: `pc pc-${level}`, text: fmtPc(totalPc) })),
  el("div", { class: "vals" },
    el("span", {}, "total Pc ", el("b", { text: fmtPc(totalPc) })),
    el("span", {}, "fuel ", el("b", { text: `${num(fuel, 3)} m/s` })),
    el("span", {}, "reward ", el("b", { text: compact(reward) }))));
  if (runId) {
    const safe = `${state.name}_${label}`.replace(/[^A-Za-z0-9_.-]+/g, "_");
    li.append(el("div", { class: "exports" },
      "export ",
      exportLink(`/api/runs/${encodeURIComponent(runId)}/plan.json`, `${safe}.json`, "JSON"),
      exportLink(`/api/runs/${encodeURIComponent(runId)}/plan.opm`, `${safe}.opm`, "OPM", opmQuery)));
  }
  return li;
}

/** The OPM export's spacecraft mass and Isp (for MAN_DELTA_MASS) from the plan panel's fields. */
function opmQuery() {
  const query = new URLSearchParams();
  const mass = $("mass-input").value.trim();
  const isp = $("isp-input").value.trim();
  if (mass) query.set("mass_kg", mass);
  if (isp) query.set("isp_s", isp);
  return query.toString();
}

/** A download link; `query()` adds the current settings to the address when it is followed. */
function exportLink(href, filename, text, query = () => "") {
  return el("a", {
    href, download: filename, text, dataset: { format: text.toLowerCase() },
    onclick: async (event) => {
      event.preventDefault();
      event.stopPropagation();
      await busy(`exporting ${text}`, async () => {
        const settings = query();
        const response = await fetch(settings ? `${href}?${settings}` : href, { headers: withToken() });
        if (!response.ok) {
          if (response.status === 401) askForToken();
          let detail = response.statusText;
          try {
            const data = await response.json();
            detail = detailText(data.detail);
          } catch { /* not JSON */ }
          throw new ApiError(`${text} export: ${detail} (HTTP ${response.status})`);
        }
        const url = URL.createObjectURL(await response.blob());
        const a = el("a", { href: url, download: filename });
        document.body.append(a);
        a.click();
        a.remove();
        setTimeout(() => URL.revokeObjectURL(url), 5000);
      });
    },
  });
}

async function selectPlan(key) {
  if (key !== "baseline" && !state.details.has(key)) {
    const ok = await busy("loading plan", async () => {
      const run = await api(`/api/runs/${encodeURIComponent(key)}`);
      state.details.set(key, run);
      return true;
    });
    if (!ok) return;
  }
  state.selected = key;
  const view = currentView();
  if (scene && view) scene.setView(view);
  renderAll();
}

function currentRun() {
  if (!state.selected || state.selected === "baseline") return null;
  return state.details.get(state.selected) || null;
}

function currentView() {
  const run = currentRun();
  return run ? run.view : state.baseline && state.baseline.view;
}

// ------------------------------------------------------------------ tables and values

function renderAll() {
  renderAlertBanner();
  renderCdm();
  renderPlans();
  renderTables();
  renderResults();
  renderBurns();
  draw2D();
}

function renderSummary() {
  const s = state.scenario || {};
  const view = state.baseline && state.baseline.view;
  const objects = (s.objects || []).length;
  const parts = [state.name, `${objects} object${objects === 1 ? "" : "s"}`];
  if (view) {
    const end = view.start_mjd2000 + view.duration_s / 86400;
    parts.push(`${utc(view.start_mjd2000)} → ${utc(end)} UTC (${(view.duration_s / 3600).toFixed(1)} h)`);
  }
  parts.push(`Pc threshold ${fmtPc(state.threshold)}`);
  $("scenario-summary").textContent = parts.join("  ·  ");
}

/** The alert banner: what the situation is without maneuver, and with a plan selected whether the plan
 *  clears it (green) or not (red: the conjunctions that stay above the threshold, and why). */
function renderAlertBanner() {
  const banner = $("alert-banner");
  clear(banner);
  if (!state.baseline) {
    banner.hidden = true;
    return;
  }
  const run = currentRun();
  const [level, ...lines] = run && run.outcome ? planBanner(run) : situationBanner();
  banner.className = `banner ${level}`;
  banner.dataset.level = level;
  banner.append(el("span", { class: "label", text: { danger: "⚠ ALERT", caution: "CAUTION", ok: "OK" }[level] }),
    el("span", { text: lines[0] }));
  for (const line of lines.slice(1)) banner.append(el("span", { class: "sub", text: line }));
  banner.hidden = false;
}

/** [level, text] of the situation without maneuver: danger when a conjunction is above the threshold,
 *  caution when none is but their total Pc is, ok otherwise. */
function situationBanner() {
  const conj = state.baseline.outcome.conjunctions || [];
  const above = conj.filter((c) => c.pc > state.threshold);
  const total = state.baseline.outcome.total_pc;
  if (above.length) {
    const worst = mostDangerous(above);
    return ["danger", `${above.length} conjunction${above.length === 1 ? "" : "s"} above the Pc threshold `
      + `${fmtPc(state.threshold)}: highest Pc ${fmtPc(worst.pc)}, ${worst.object} at ${utc(worst.tca_mjd2000)} UTC; `
      + `total Pc ${fmtPc(total)} without maneuver.`];
  }
  if (total > state.threshold) {
    return ["caution", `No conjunction is above the Pc threshold ${fmtPc(state.threshold)} alone, but together `
      + `(${conj.length} approaches) their total Pc ${fmtPc(total)} is above it.`];
  }
  return ["ok", `No conjunction above the Pc threshold ${fmtPc(state.threshold)} (total Pc ${fmtPc(total)}).`];
}

/** [level, text, details…] of the selected plan, from its verdict (spacenav.verdict): ok when it brings
 *  the total Pc to the threshold or below, danger ("not mitigated") otherwise. */
function planBanner(run) {
  const verdict = run.verdict || null;
  const threshold = verdict ? verdict.threshold_pc : (run.view ? run.view.threshold_pc : state.threshold);
  const total = run.outcome.total_pc;
  const mitigated = verdict ? verdict.mitigated : total <= threshold;
  const who = `${run.agent || "the"} plan`;
  const cost = `fuel ${num(run.outcome.fuel_mps, 3)} m/s`;
  if (mitigated) {
    const before = (state.baseline.outcome.conjunctions || []).filter((c) => c.pc > state.threshold).length;
    return ["ok", `Mitigated — ${who} clears every conjunction: total Pc ${fmtPc(total)} ≤ threshold `
      + `${fmtPc(threshold)} (${before} above it without maneuver, total Pc ${fmtPc(state.baseline.outcome.total_pc)}); ${cost}.`];
  }
  const above = verdict ? verdict.above_threshold : (run.outcome.conjunctions || []).filter((c) => c.pc > threshold);
  const named = above.map((c) => `${c.object} (TCA ${utc(c.tca_mjd2000)} UTC, Pc ${fmtPc(c.pc)})`);
  const lines = [`NOT mitigated — ${who} leaves the total Pc ${fmtPc(total)} above the threshold ${fmtPc(threshold)}; ${cost}.`,
    named.length ? `Still above it: ${named.join(", ")}.` : "No single conjunction is above it: their total is."];
  if (verdict && verdict.reasons && verdict.reasons.length) lines.push(`Why: ${verdict.reasons.join("; ")}.`);
  return ["danger", ...lines];
}

/** The CDMs of a CDM upload as `spacenav cdm` lists them: our Pc beside the CDM's, the HBR and its source. */
function renderCdm() {
  const rows = state.cdm || [];
  $("cdm-section").hidden = !rows.length;
  const body = clear($("cdm-table").tBodies[0]);
  const source = (text) => (text === "--hbr" ? "the HBR field" : text);
  for (const a of rows) {
    body.append(el("tr", { dataset: { object: a.object, valid2d: String(a.pc_2d_valid) } },
      el("td", { text: a.object, title: `${a.file}: ${a.primary} × ${a.object}` }),
      el("td", { text: a.tca_utc.replace("T", " ").slice(0, 19) }),
      el("td", { class: "num", text: num(a.hbr_m, 2) }),
      el("td", { class: "hbr-source", text: source(a.hbr_source) }),
      el("td", { class: "num" }, el("span", { class: `pc pc-${pcLevel(a.pc, state.threshold)}`, text: fmtPc(a.pc) })),
      el("td", { class: "num", text: a.cdm_pc === null ? "—" : `${fmtPc(a.cdm_pc)}${a.cdm_pc_method ? ` (${a.cdm_pc_method})` : ""}` }),
      el("td", {
        class: a.pc_2d_valid ? "" : "warn", text: a.pc_2d_valid ? "yes" : "no",
        title: (a.pc_2d_reasons || []).join("; ") || "the encounter is short and fast enough for a 2D Pc",
      })));
  }
}

function renderTables() {
  const base = state.baseline;
  const beforeRows = base ? base.outcome.conjunctions : [];
  fillConjTable($("before-table"), beforeRows, base ? "No close approach within the screening distance." : "Load a scenario.");
  const run = currentRun();
  const title = $("after-title");
  if (run && run.outcome) {
    title.textContent = `(${run.agent || "selected plan"})`;
    fillConjTable($("after-table"), run.outcome.conjunctions, "No close approach within the screening distance: every pass is farther than the gate.");
  } else if (base && state.selected === "baseline") {
    title.textContent = "(no maneuver selected: same as before)";
    fillConjTable($("after-table"), [], "Select a candidate plan to see its conjunctions.");
  } else {
    title.textContent = "(select a plan)";
    fillConjTable($("after-table"), [], "Select a candidate plan.");
  }
}

/** Sort keys of the conjunction tables (their headers' data-sort). */
const SORT_KEYS = {
  object: (c) => c.object,
  tca: (c) => c.tca_mjd2000,
  miss: (c) => c.miss_distance_m,
  speed: (c) => c.relative_speed_mps,
  pc: (c) => c.pc,
};

/** Click on a header: sort by that column (again: reverse the order). Pc starts descending. */
function sortTable(tableId, key) {
  const current = state.sort[tableId];
  const descending = current.key === key ? !current.descending : key === "pc";
  state.sort[tableId] = { key, descending };
  renderTables();
}

/** The rows in the table's order (default: the highest Pc first); missing values last. */
function sortedRows(tableId, conjunctions) {
  const { key, descending } = state.sort[tableId];
  const value = SORT_KEYS[key];
  const missing = (v) => v === null || v === undefined || (typeof v === "number" && !Number.isFinite(v));
  return [...(conjunctions || [])].sort((a, b) => {
    const [va, vb] = [value(a), value(b)];
    if (missing(va) || missing(vb)) return missing(va) - missing(vb);
    const order = typeof va === "string" ? va.localeCompare(vb) : va - vb;
    return (descending ? -order : order) || a.tca_mjd2000 - b.tca_mjd2000;
  });
}

function fillConjTable(table, conjunctions, emptyText) {
  const body = clear(table.tBodies[0]);
  const { key, descending } = state.sort[table.id];
  for (const th of table.tHead.querySelectorAll("th[data-sort]")) {
    th.setAttribute("aria-sort", th.dataset.sort === key ? (descending ? "descending" : "ascending") : "none");
  }
  const rows = sortedRows(table.id, conjunctions);
  if (!rows.length) {
    body.append(el("tr", { class: "empty" }, el("td", { class: "empty", colspan: 5, text: emptyText })));
    return;
  }
  for (const c of rows) {
    const level = pcLevel(c.pc, state.threshold);
    const selected = state.conj && state.conj.object === c.object && Math.abs(state.conj.tca_mjd2000 - c.tca_mjd2000) < 0.01;
    body.append(el("tr", {
      class: selected ? "selected" : "",
      dataset: { object: c.object, pc: String(c.pc), level, tca: String(c.tca_mjd2000) },
      onclick: () => selectConjunction(c),
    },
    el("td", { text: c.object + (c.kind && c.kind !== "tca" ? ` (${c.kind})` : ""), title: c.object }),
    el("td", { text: utc(c.tca_mjd2000).slice(5), title: `${utc(c.tca_mjd2000)} UTC` }), // MM-DD hh:mm:ss
    el("td", { class: "num", text: num(c.miss_distance_m, 1) }),
    el("td", { class: "num", text: num(c.relative_speed_mps, 1) }),
    el("td", { class: "num" }, el("span", { class: `pc pc-${level}`, text: fmtPc(c.pc) }))));
  }
}

function selectConjunction(c) {
  state.conj = { object: c.object, tca_mjd2000: c.tca_mjd2000 };
  renderTables();
  draw2D();
  const view = currentView();
  if (!scene || !view) return;
  const tca_s = (c.tca_mjd2000 - view.start_mjd2000) * 86400;
  const match = nearest([...(view.conjunctions || []), ...(view.conjunctions_nominal || [])], c.object, tca_s);
  if (match) scene.focusOn(match.position_km);
  setTime(Math.max(0, tca_s - 2.5 * scene.alertWindow()));
}

const ELEMENT_UNITS = { a: "m", e: "", i: "rad", raan: "rad", argp: "rad", mean_anomaly: "rad" };

function renderResults() {
  const body = clear($("results-table").tBodies[0]);
  const base = state.baseline && state.baseline.outcome;
  const run = currentRun();
  const after = run && run.outcome;
  $("results-plan-head").textContent = run ? run.agent || "selected plan" : "selected plan";
  if (!base) return;
  const row = (label, key, b, a, fmt, lowerIsBetter = true) => {
    let cls = "";
    if (after && lowerIsBetter !== null && Number.isFinite(a) && Number.isFinite(b) && a !== b) {
      cls = (a < b) === lowerIsBetter ? "better" : "worse";
    }
    body.append(el("tr", { dataset: { key } },
      el("td", { text: label }),
      el("td", { id: `result-${key}-before`, class: "num", dataset: { value: String(b) }, text: fmt(b) }),
      el("td", { id: `result-${key}-after`, class: `num ${cls}`, dataset: { value: after ? String(a) : "" }, text: after ? fmt(a) : "—" })));
  };
  row("Total Pc", "total-pc", base.total_pc, after && after.total_pc, fmtPc);
  row("Fuel (m/s)", "fuel", base.fuel_mps, after && after.fuel_mps, (v) => num(v, 4));
  row("Reward", "reward", base.reward, after && after.reward, compact, false);
  const devs = { ...(base.deviations || {}), ...((after && after.deviations) || {}) };
  for (const key of Object.keys(devs)) {
    const unit = ELEMENT_UNITS[key] !== undefined ? ELEMENT_UNITS[key] : "";
    row(`Δ${key}${unit ? ` (${unit})` : ""}`, `dev-${key}`, base.deviations ? base.deviations[key] : NaN,
      after && after.deviations ? after.deviations[key] : NaN, compact, null);
  }
  const comps = { ...(base.reward_components || {}), ...((after && after.reward_components) || {}) };
  for (const key of Object.keys(comps)) {
    row(`reward: ${key}`, `reward-${key}`, (base.reward_components || {})[key],
      after && after.reward_components ? after.reward_components[key] : NaN, compact, false);
  }
  const violations = clear($("violations"));
  for (const v of (after && after.violations) || []) violations.append(el("li", { text: v.message, title: v.code }));
  // close approaches whose 2D Pc is not to be trusted (spacenav.planning.validity_warnings)
  for (const w of (state.baseline && state.baseline.warnings) || []) violations.append(el("li", { text: `warning: ${w}` }));
  $("plan-message").textContent = run && run.message ? run.message : "";
  $("rescreen-summary").textContent = run && run.rescreen ? rescreenText(run.rescreen) : "";
}

/** One line on a plan's re-screen against the catalog (spacenav.rescreen). */
function rescreenText(r) {
  const added = (r.added_objects || []).flat();
  return `Re-screened against ${r.catalog} (${r.objects} objects, within ${num(r.threshold_m / 1000, 1)} km): `
    + `${r.approaches.length} approach${r.approaches.length === 1 ? "" : "es"}, total Pc ${fmtPc(r.total_pc)}, `
    + `${r.uncounted_dangerous} dangerous not counted in the reward; ${r.rounds} round${r.rounds === 1 ? "" : "s"}`
    + (added.length ? `, added ${added.join(", ")}` : "") + ".";
}

function renderBurns() {
  const body = clear($("burns-table").tBodies[0]);
  const run = currentRun();
  const plan = run && (Array.isArray(run.plan) ? run.plan : run.plan && run.plan.impulses);
  if (!plan || !plan.length) {
    body.append(el("tr", {}, el("td", { class: "empty", colspan: 4, text: run ? "no burn: the plan is “no maneuver”" : "no plan selected" })));
    return;
  }
  for (const imp of plan) {
    const dv = imp.dv_rtn_mps || [NaN, NaN, NaN];
    body.append(el("tr", {},
      el("td", { text: utc(imp.epoch_mjd2000) }),
      ...dv.map((v) => el("td", { class: "num", text: num(v, 4) }))));
  }
}

// ------------------------------------------------------------------ 2D views

function nearest(list, object, tca_s, within = 900) {
  let best = null;
  for (const c of list || []) {
    if (c.object !== object) continue;
    const d = Math.abs(c.tca_s - tca_s);
    if (d <= within && (!best || d < Math.abs(best.tca_s - tca_s))) best = c;
  }
  return best;
}

let drawPending = false;
function draw2D() {
  if (drawPending) return;
  drawPending = true;
  requestAnimationFrame(() => {
    drawPending = false;
    const view = currentView();
    drawDistance($("distance-plot"), view, scene ? scene.time : null);
    drawBPlaneNow(view);
  });
}

function drawBPlaneNow(view) {
  const title = $("bplane-title");
  if (!view || !state.conj) {
    title.textContent = "";
    drawBPlane($("bplane-plot"), null);
    return;
  }
  const base = state.baseline.view;
  const tca_s = (state.conj.tca_mjd2000 - base.start_mjd2000) * 86400;
  const before = nearest(base.conjunctions_nominal || base.conjunctions, state.conj.object, tca_s);
  const run = currentRun();
  const after = run ? nearest(run.view.conjunctions, state.conj.object, tca_s) : null;
  title.textContent = `(${state.conj.object} at ${utc(state.conj.tca_mjd2000, false)} UTC)`;
  drawBPlane($("bplane-plot"), before, after, state.threshold, Boolean(run));
}

// ------------------------------------------------------------------ playback

function setupPlayback() {
  const slider = $("time-slider");
  slider.addEventListener("input", () => {
    const view = currentView();
    if (!view || !scene) return;
    scene.setTime((Number(slider.value) / Number(slider.max)) * view.duration_s);
    onPlaybackTime(scene.time, true);
  });
  $("play-button").addEventListener("click", () => setPlaying(!state.playing));
  $("next-tca").addEventListener("click", () => {
    const view = currentView();
    if (!view || !scene) return;
    const w = scene.alertWindow();
    const danger = (list) => (list || []).filter((c) => c.dangerous).map((c) => c.tca_s);
    let tcas = danger(view.conjunctions);
    if (!tcas.length) tcas = danger(view.conjunctions_nominal);
    if (!tcas.length) tcas = (view.conjunctions || []).map((c) => c.tca_s);
    tcas.sort((a, b) => a - b);
    if (!tcas.length) return;
    const next = tcas.find((t) => t - 2.5 * w > scene.time + 1) ?? tcas[0];
    const conj = [...(view.conjunctions || []), ...(view.conjunctions_nominal || [])].find((c) => c.tca_s === next);
    if (conj) {
      scene.focusOn(conj.position_km);
      state.conj = { object: conj.object, tca_mjd2000: conj.tca_mjd2000 };
      renderTables();
    }
    setTime(Math.max(0, next - 2.5 * w));
    setPlaying(true);
  });
  if (scene) {
    scene.player = (now) => {
      if (!state.playing) {
        state.lastFrame = null;
        return;
      }
      const view = currentView();
      if (!view) return;
      const dtWall = state.lastFrame === null ? 0 : Math.min(0.1, (now - state.lastFrame) / 1000);
      state.lastFrame = now;
      let speed = Number($("speed-select").value);
      // slow down near a dangerous TCA so that the approach can be watched
      const w = scene.alertWindow();
      const near = [...(view.conjunctions || []), ...(view.conjunctions_nominal || [])]
        .some((c) => c.dangerous && Math.abs(c.tca_s - scene.time) < 2 * w);
      if (near) speed = Math.min(speed, w / 2);
      scene.advance(dtWall * speed);
      if (scene.time >= view.duration_s) setPlaying(false);
    };
  }
}

function setPlaying(on) {
  state.playing = on && Boolean(currentView());
  const button = $("play-button");
  button.textContent = state.playing ? "❚❚" : "▶";
  button.dataset.playing = state.playing ? "true" : "false";
  if (state.playing && scene && currentView() && scene.time >= currentView().duration_s) setTime(0);
}

function setTime(t) {
  if (!scene) return;
  scene.setTime(t);
  onPlaybackTime(t, true);
}

let lastPlotAt = 0;
function onPlaybackTime(t, force = false) {
  const view = currentView();
  if (!view) return;
  const slider = $("time-slider");
  slider.value = String(Math.round((t / view.duration_s) * Number(slider.max)));
  $("time-label").textContent = scene.timeLabel(t);
  const now = performance.now();
  if (force || now - lastPlotAt > 150) {
    lastPlotAt = now;
    draw2D();
  }
}

init();
