// One campaign, live: progress, success rates per cell with Wilson intervals, comparisons,
// training jobs with learning curves, the report's plots and files, the event log.

import { api, blobUrl, download, follow } from "./api.js";
import { actions, rateText, why } from "./campaigns.js";
import { curveMetrics, legend, lineChart } from "./charts.js";
import { badge, duration, h, num, progressBar, pct, pvalue, replace, table, throttle, when } from "./dom.js";

const PLOT_FILES = [
  ["success_rates.png", "Success rate per object and policy (95% Wilson intervals; red triangles: damage rate)"],
  ["transfer.png", "Transfer: success rate by training object and tested object"],
  ["scores.png", "Prehensile and quality scores per policy"],
  ["reference.png", "The paper's figures drawn from our trials (dots: trials; line: mean per setting)"],
];
const SVG = "http://www.w3.org/2000/svg";

function ciBar(rate, lo, hi) {
  const svg = document.createElementNS(SVG, "svg");
  svg.setAttribute("viewBox", "-3 0 106 10"); // room for the dot at 0% and 100%
  svg.setAttribute("class", "ci");
  const add = (tag, attrs) => {
    const el = document.createElementNS(SVG, tag);
    for (const [k, v] of Object.entries(attrs)) el.setAttribute(k, String(v));
    svg.append(el);
  };
  add("rect", { x: 0, y: 4, width: 100, height: 2, class: "ci-axis" });
  if (lo !== null && hi !== null) add("rect", { x: 100 * lo, y: 2, width: Math.max(0.8, 100 * (hi - lo)), height: 6, class: "ci-range" });
  if (rate !== null) add("circle", { cx: 100 * rate, cy: 5, r: 2.6, class: "ci-rate" });
  return svg;
}

function trialsLink(name, filters, text) {
  const query = new URLSearchParams(Object.entries(filters).filter(([, v]) => v !== null && v !== undefined && v !== ""));
  return h("a", { href: `#/campaigns/${encodeURIComponent(name)}/trials${query.size ? `?${query}` : ""}` }, text);
}

function cellsTable(name, report) {
  const keys = report.group_by;
  const rows = report.cells.map((c) => ({
    attrs: { "data-cell": keys.map((k) => c[k] ?? "-").join("|") },
    cells: [
      ...keys.map((k) => c[k] ?? "–"),
      trialsLink(name, Object.fromEntries(keys.map((k) => [k, c[k]])), String(c.n)),
      String(c.successes), h("strong", {}, pct(c.rate)),
      c.ci_low === null ? "–" : `${pct(c.ci_low)} – ${pct(c.ci_high)}`,
      ciBar(c.rate, c.ci_low, c.ci_high),
      num(c.prehensile_mean), num(c.quality_mean), pct(c.damage_rate), String(c.errors),
    ],
  }));
  const n = keys.length;
  return table([...keys.map((k) => k.replace("_", " ")), "n", "successes", "rate", "95% Wilson CI", "0 – 100%", "prehensile", "quality", "damage", "errors"],
    rows, { numeric: [n, n + 1, n + 2, n + 3, n + 5, n + 6, n + 7, n + 8], id: "cells", empty: "No trial has finished yet." });
}

function comparisonsTable(report) {
  const rows = report.comparisons.map((c) => {
    const significant = c.p_adjusted !== null && c.p_adjusted < report.alpha;
    const better = c.z > 0 ? c.a : c.z < 0 ? c.b : "neither";
    return [
      `${c.a} vs ${c.b}`, c.test === "mcnemar" ? "McNemar (exact)" : "Wilcoxon signed-rank", c.pair_by, String(c.n_pairs),
      num(c.statistic, 3), num(c.z, 3), pvalue(c.p_value), pvalue(c.p_adjusted), num(c.effect_size, 3),
      c.p_adjusted === null ? "–" : h("span", { class: significant ? "sig" : "nsig" }, `${significant ? "significant" : "not significant"} (better: ${better})`),
      (c.notes || []).join("; "),
    ];
  });
  return table(["comparison", "test", "paired by", "pairs", "statistic", "z", "p", `p (${report.correction})`, "effect size r", `at α = ${report.alpha}`, "notes"],
    rows, { numeric: [3, 4, 5, 6, 7, 8], id: "comparisons", empty: "The spec's analysis section asks for no comparison." });
}

function policiesTable(snap) {
  const rows = (snap.policies || []).map((p) => [p.policy, `${p.done} / ${p.total}`, String(p.successes), pct(p.success_rate), String(p.errored)]);
  return table(["policy", "done", "successes", "live success rate", "errored"], rows, { numeric: [1, 2, 3, 4], id: "live-policies", empty: "" });
}

function trainingSection(data) {
  const jobs = data.jobs;
  if (!jobs.length) return h("p", { class: "empty", id: "training-empty" }, "This campaign trains nothing: every policy is used as it is.");
  const rows = jobs.map((j) => [
    j.kind, j.policies.join(", ") || "–", j.policy_type || "–", j.object || "pooled", badge(j.state),
    j.total_timesteps ? `${num(j.timesteps, 0)} / ${num(j.total_timesteps, 0)}` : "–",
    num(j.mean_return), pct(j.success_rate), j.steps_per_s ? num(j.steps_per_s, 0) : "–", duration(j.eta_s),
    j.error ? h("span", { class: "errors" }, j.error) : "",
  ]);
  const metrics = curveMetrics(jobs);
  const curves = metrics.length
    ? h("div", { id: "curves" }, legend(jobs), h("div", { class: "charts" }, metrics.map((m) => lineChart(m, jobs))))
    : h("p", { class: "empty", id: "curves-empty" }, "No learning curve recorded: these jobs are fits without training steps, or their curves have not arrived yet.");
  return [table(["kind", "policies", "type", "object", "state", "timesteps", "mean return", "success", "steps/s", "ETA", "error"], rows,
    { numeric: [5, 6, 7, 8, 9], id: "training" }), curves];
}

export async function renderCampaign(root, { name }, ctx) {
  const path = `/campaigns/${encodeURIComponent(name)}`;
  const controller = new AbortController();
  const { signal } = controller;
  const header = h("div", { class: "head" });
  const progress = h("section", { id: "progress" });
  const cells = h("section", { id: "cells-section" }, h("p", { class: "empty" }, "loading…"));
  const comparisons = h("section", {});
  const training = h("section", {}, h("p", { class: "empty" }, "loading…"));
  const plots = h("div", { class: "plots", id: "plots" }, h("p", { class: "empty" }, "drawing the report's plots…"));
  const events = h("section", {});
  const plotsButton = h("button", { type: "button", onclick: () => loadPlots() }, "Redraw plots");
  replace(root,
    h("p", { class: "crumbs" }, h("a", { href: "#/campaigns" }, "Campaigns"), " / ", name),
    header, progress,
    h("h2", {}, "Success rates per cell"), cells,
    h("h2", {}, "Comparisons"), comparisons,
    h("h2", {}, "Training"), training,
    h("h2", {}, "Report plots ", plotsButton), plots,
    h("h2", {}, "Events"), events);
  let snap = await api(path, { signal });
  let queue = await api("/queue", { signal });
  let finished = -1;
  let plotUrls = [];

  function drawHeader() {
    const downloads = ["md", "html", "json"].map((fmt) => h("button", {
      type: "button", "data-download": fmt,
      onclick: () => download(`${path}/report?format=${fmt}`, `${name}.report.${fmt}`).catch(ctx.error),
    }, `report.${fmt}`));
    replace(header,
      h("h1", {}, name, " ", badge(snap.state)),
      h("p", { class: "meta" }, `owner ${snap.owner || "–"} · priority ${snap.priority} · submitted ${when(snap.created_at)}`
        + (snap.started_at ? ` · started ${when(snap.started_at)}` : "") + (snap.finished_at ? ` · finished ${when(snap.finished_at)}` : "")),
      why(snap, queue) ? h("p", { class: "why", id: "why" }, why(snap, queue)) : null,
      h("p", { class: "actions" }, actions(snap, refresh, ctx.error),
        trialsLink(name, {}, "Trials →"), h("span", { class: "downloads" }, "Download: ", downloads)));
  }

  function drawProgress() {
    const [rate, eta] = rateText(snap);
    replace(progress,
      h("div", { class: "progress big" }, progressBar(snap)),
      h("p", { class: "counts", id: "counts" },
        `${snap.done} done · ${snap.errored} errored · ${snap.running} running · ${snap.pending} pending · ${snap.cancelled} cancelled · ${snap.total} trials`
        + (snap.state === "running" ? ` · ${rate} · ETA ${eta}` : "")),
      policiesTable(snap));
  }

  const loadCells = throttle(async () => {
    try {
      const report = await api(`${path}/cells`, { signal });
      replace(cells, report.notes.length ? h("ul", { class: "notes" }, report.notes.map((n) => h("li", {}, n))) : null, cellsTable(name, report));
      replace(comparisons, comparisonsTable(report));
    } catch (e) { if (!signal.aborted) ctx.error(e); }
  }, 2000);

  const loadTraining = throttle(async () => {
    try { replace(training, trainingSection(await api(`${path}/training`, { signal }))); } catch (e) { if (!signal.aborted) ctx.error(e); }
  }, 3000);

  async function loadEvents() {
    const list = (await api(path, { signal })).events || [];
    replace(events, table(["when", "kind", "message"], [...list].reverse().map((e) => [when(e.at), e.kind, e.message]), { id: "events", empty: "no event" }));
  }

  async function loadPlots() {
    try {
      const written = await api(`${path}/report/files`, { method: "POST", signal });
      const urls = [];
      const figures = [];
      for (const [file, title] of PLOT_FILES) {
        if (!written.files.includes(file)) continue;
        const url = await blobUrl(`${path}/report/files/${file}`, { signal });
        urls.push(url);
        figures.push(h("figure", {}, h("img", { src: url, alt: title, "data-plot": file }), h("figcaption", {}, title)));
      }
      plotUrls.forEach((u) => URL.revokeObjectURL(u));
      plotUrls = urls;
      replace(plots, figures.length ? figures : h("p", { class: "empty" }, "No plot yet: nothing has finished."));
    } catch (e) { if (!signal.aborted) ctx.error(e); }
  }
  const throttledPlots = throttle(loadPlots, 20000);

  async function refresh() {
    snap = { ...snap, ...(await api(path, { signal })) };
    queue = await api("/queue", { signal });
    onSnapshot(snap, false);
    ensureStream();
  }

  function onSnapshot(data, ended) {
    snap = { ...snap, ...data };
    drawHeader();
    drawProgress();
    const now = snap.done + snap.errored;
    if (now !== finished || ended) {
      finished = now;
      loadCells();
      loadEvents().catch(() => {});
      if (ended) loadPlots(); else throttledPlots();
    }
    // {state: count} today; a list of jobs with a state each once RL training reports them.
    const training = snap.training || {};
    const jobsMoving = Array.isArray(training)
      ? training.some((job) => job.state !== "done")
      : Object.keys(training).some((state) => state !== "done");
    if (jobsMoving || ended) loadTraining();
  }

  // One event stream while the campaign is queued or running (again, after a resume).
  let streaming = false;
  function ensureStream() {
    if (streaming || signal.aborted || !["queued", "running"].includes(snap.state)) return;
    streaming = true;
    follow(`${path}/events`, (type, data) => {
      if (type === "end") api("/queue", { signal }).then((q) => { queue = q; onSnapshot(data, true); }).catch(() => {});
      else onSnapshot(data, false);
    }, signal).catch((e) => { if (!signal.aborted) ctx.error(e); }).finally(() => { streaming = false; });
  }

  onSnapshot(snap, false);
  loadTraining();
  loadPlots();
  ensureStream();
  return () => {
    controller.abort();
    plotUrls.forEach((u) => URL.revokeObjectURL(u));
  };
}
