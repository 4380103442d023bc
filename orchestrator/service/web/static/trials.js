// A campaign's trials: a filterable, paged table, live while the campaign runs; one trial's
// outcome, scores, error and MCAP log.

import { api, download, follow } from "./api.js";
import { badge, h, num, replace, table, throttle, when } from "./dom.js";

const PAGE = 100;
const FILTERS = ["policy", "object", "condition", "block", "trained_on", "state", "success"];
// Seed 000, Table II.
const PREHENSILE = ["fails to clutch", "slips right after lift-off", "slips mid-way", "slips close to landing", "complete move"];
const QUALITY = ["heavy bruises and tears", "bruises, small tears", "mid-sized marks", "light marks", "no visible modification"];

function hashFor(name, query) {
  const q = new URLSearchParams(Object.entries(query).filter(([, v]) => v !== "" && v !== null && v !== undefined));
  return `#/campaigns/${encodeURIComponent(name)}/trials${q.size ? `?${q}` : ""}`;
}

const COLUMNS = [
  { name: "#", numeric: true, cell: (_t, n) => String(n) },
  { name: "key", cell: (t, _n, name) => h("a", { href: `#/campaigns/${encodeURIComponent(name)}/trials/${encodeURIComponent(t.key)}`, class: "mono" }, t.key.slice(0, 12)) },
  { name: "block", facet: "block", cell: (t) => t.block || "–" },
  { name: "policy", cell: (t) => t.policy },
  { name: "trained on", facet: "trained_on", cell: (t) => t.trained_on || "–" },
  { name: "object", cell: (t) => t.object },
  { name: "condition", facet: "condition", cell: (t) => t.condition },
  { name: "seed", numeric: true, cell: (t) => h("span", { class: "mono seed" }, String(t.seed ?? "–")) },
  { name: "state", cell: (t) => badge(t.state) },
  { name: "success", cell: (t) => success(t.success) },
  { name: "prehensile", numeric: true, cell: (t) => num(t.prehensile_score, 1) },
  { name: "quality", numeric: true, cell: (t) => num(t.quality_score, 1) },
  { name: "peak force N", numeric: true, cell: (t) => num(t.peak_force_n, 1) },
  { name: "attempts", numeric: true, cell: (t) => String(t.attempts) },
  { name: "error", cell: (t) => (t.error ? h("span", { class: "errors", title: t.error }, t.error.split("\n")[0].slice(0, 80)) : "") },
];

function success(v) {
  if (v === null || v === undefined) return "–";
  return h("span", { class: v ? "yes" : "no" }, v ? "yes" : "no");
}

export async function renderTrials(root, { name, query }, ctx) {
  const path = `/campaigns/${encodeURIComponent(name)}`;
  const controller = new AbortController();
  const { signal } = controller;
  const offset = Math.max(0, parseInt(query.get("offset") || "0", 10) || 0);
  const chosen = Object.fromEntries(FILTERS.map((f) => [f, query.get(f) || ""]));
  const [facets, campaign] = await Promise.all([api(`${path}/facets`, { signal }), api(path, { signal })]);
  const body = h("div", {}, h("p", { class: "empty" }, "loading…"));
  const pager = h("p", { class: "pager" });

  const go = (changes) => { location.hash = hashFor(name, { ...chosen, offset: 0, ...changes }); };
  const selects = FILTERS.map((f) => {
    const options = f === "success" ? ["true", "false"] : facets[f] || [];
    const select = h("select", { name: f, id: `filter-${f}`, onchange: (e) => go({ [f]: e.target.value }) },
      h("option", { value: "" }, `any ${f.replace("_", " ")}`),
      options.map((v) => h("option", { value: v, selected: chosen[f] === v }, f === "success" ? (v === "true" ? "succeeded" : "failed") : v)));
    return h("label", {}, select);
  });
  replace(root,
    h("p", { class: "crumbs" }, h("a", { href: "#/campaigns" }, "Campaigns"), " / ",
      h("a", { href: `#/campaigns/${encodeURIComponent(name)}` }, name), " / trials"),
    h("h1", {}, `Trials of ${name} `, badge(campaign.state)),
    h("form", { class: "filters", onsubmit: (e) => e.preventDefault() }, selects,
      h("button", { type: "button", onclick: () => { location.hash = hashFor(name, {}); } }, "Clear")),
    pager, body);

  async function load() {
    const params = new URLSearchParams({ offset, limit: PAGE });
    for (const f of FILTERS) if (chosen[f]) params.set(f, chosen[f]);
    const page = await api(`${path}/trials?${params}`, { signal });
    // Block, trained-on and condition columns only where the campaign has more than one
    // value of them: a column of identical dashes only pushes the scores off the screen.
    const columns = COLUMNS.filter((c) => !c.facet || (facets[c.facet] || []).length > 1);
    const rows = page.trials.map((t, i) => ({
      attrs: { "data-key": t.key, "data-state": t.state },
      cells: columns.map((c) => c.cell(t, offset + i + 1, name)),
    }));
    replace(body, table(columns.map((c) => c.name), rows,
      { numeric: columns.flatMap((c, i) => (c.numeric ? [i] : [])), id: "trials", empty: "No trial matches these filters." }));
    const last = Math.min(page.total, offset + page.trials.length);
    replace(pager, `${page.total ? offset + 1 : 0}–${last} of ${page.total} trials `,
      offset > 0 ? h("a", { href: hashFor(name, { ...chosen, offset: Math.max(0, offset - PAGE) }) }, "← previous") : null, " ",
      last < page.total ? h("a", { href: hashFor(name, { ...chosen, offset: offset + PAGE }), id: "next-page" }, "next →") : null);
  }

  await load();
  if (["queued", "running"].includes(campaign.state)) {
    const reload = throttle(() => load().catch((e) => { if (!signal.aborted) ctx.error(e); }), 2000);
    follow(`${path}/events`, () => reload(), signal).catch(() => {});
  }
  return () => controller.abort();
}

function score(value, labels) {
  if (value === null || value === undefined) return "–";
  // Operators score whole steps; the simulation's scores may fall between two of them.
  const label = labels[Math.round(value)];
  const near = Number.isInteger(value) ? "" : "nearest: ";
  return `${num(value, 1)}${label ? ` (${near}${Math.round(value)} ${label})` : ""}`;
}

export async function renderTrial(root, { name, key }, ctx) {
  const path = `/campaigns/${encodeURIComponent(name)}/trials/${encodeURIComponent(key)}`;
  const t = await api(path);
  const facts = [
    ["state", badge(t.state)], ["block", t.block], ["policy", `${t.policy} (${t.policy_type || "–"})`],
    ["trained on", t.trained_on || "–"], ["object", t.object], ["condition", t.condition],
    ["seed", t.seed], ["backend", t.backend || "–"], ["node", t.node || "–"], ["attempts", t.attempts],
    ["started", when(t.started_at)], ["finished", when(t.finished_at)], ["wall time", t.wall_s ? `${num(t.wall_s, 2)} s` : "–"],
  ];
  const outcome = [
    ["success", success(t.success)], ["prehensile score", score(t.prehensile_score, PREHENSILE)],
    ["quality score", score(t.quality_score, QUALITY)], ["peak force", t.peak_force_n === null ? "–" : `${num(t.peak_force_n, 2)} N`],
    ["lift height", t.lift_height_m === null ? "–" : `${num(100 * t.lift_height_m, 1)} cm`],
    ["duration", t.duration_s === null ? "–" : `${num(t.duration_s, 2)} s`],
    ["slip time", t.slip_time_s === null ? "–" : `${num(t.slip_time_s, 2)} s`],
    ["grasped weight", t.grasped_weight_g === null ? "–" : `${num(t.grasped_weight_g, 1)} g`],
  ];
  const dl = (pairs, id) => h("dl", { class: "facts", id }, pairs.map(([k, v]) => [h("dt", {}, k), h("dd", {}, v ?? "–")]));
  const extras = Object.keys(t.extras || {}).length ? h("pre", { class: "json" }, JSON.stringify(t.extras, null, 2)) : h("p", { class: "empty" }, "none");
  const file = `${t.key}.mcap`;
  const mcap = t.mcap_path
    ? [h("p", {}, h("button", { type: "button", id: "mcap", onclick: () => download(`${path}/mcap`, file).catch(ctx.error) }, `Download ${file}`)),
      h("p", { class: "hint", id: "mcap-hint" }, "Open it in Foxglove (desktop app or its web app): Open local file…, pick ", h("code", {}, file),
        " (or drop it on the window). Wrist and object poses are on foxglove.FrameTransforms, the table, produce and hand on a foxglove.SceneUpdate; "
        + "taxels, motor positions and commands, contact forces, phase events and the outcome have channels of their own. On the head node, ",
        h("code", {}, `graspcamp trial path ${t.key.slice(0, 12)}`), " prints the file's path.")]
    : h("p", { class: "empty" }, t.state === "done" ? "This trial's backend writes no MCAP log." : "No MCAP log: the trial has not finished.");
  replace(root,
    h("p", { class: "crumbs" }, h("a", { href: "#/campaigns" }, "Campaigns"), " / ",
      h("a", { href: `#/campaigns/${encodeURIComponent(name)}` }, name), " / ",
      h("a", { href: `#/campaigns/${encodeURIComponent(name)}/trials` }, "trials"), " / ", t.key.slice(0, 12)),
    h("h1", {}, "Trial ", h("span", { class: "mono" }, t.key)),
    h("div", { class: "columns" },
      h("section", {}, h("h2", {}, "Trial"), dl(facts, "trial-facts")),
      h("section", {}, h("h2", {}, "Outcome"), dl(outcome, "outcome"), h("h3", {}, "Extras"), extras)),
    t.error ? [h("h2", {}, "Error"), h("pre", { class: "error", id: "trial-error" }, t.traceback || t.error)] : null,
    h("h2", {}, "MCAP log"), mcap);
  return () => {};
}
