// Learning curves as inline SVG (no charting library): one chart per metric, a line per job.

const SVG = "http://www.w3.org/2000/svg";
const PALETTE = ["#4c72b0", "#dd8452", "#55a868", "#c44e52", "#8172b3", "#937860", "#da8bc3", "#8c8c8c"];
const SKIP = new Set(["step", "wall_s"]);

function s(tag, attrs = {}, text) {
  const el = document.createElementNS(SVG, tag);
  for (const [k, v] of Object.entries(attrs)) el.setAttribute(k, String(v));
  if (text !== undefined) el.textContent = text;
  return el;
}

function ticks(lo, hi, count = 5) {
  if (hi === lo) return [lo];
  const raw = (hi - lo) / count;
  const mag = 10 ** Math.floor(Math.log10(raw));
  const step = [1, 2, 5, 10].map((m) => m * mag).find((st) => st >= raw) || raw;
  const out = [];
  for (let v = Math.ceil(lo / step) * step; v <= hi + step * 1e-9; v += step) out.push(Number(v.toPrecision(12)));
  return out;
}

// Tick labels with as many decimals as the tick step needs, so one axis reads "0.20 0.40 … 1.00".
function labeller(values) {
  const step = values.length > 1 ? Math.abs(values[1] - values[0]) : Math.abs(values[0]) || 1;
  const big = Math.max(...values.map(Math.abs));
  if (big >= 1e6) return (v) => v === 0 ? "0" : `${(v / 1e6).toFixed(Math.max(0, -Math.floor(Math.log10(step / 1e6))))}M`;
  if (big >= 1e4) return (v) => v === 0 ? "0" : `${(v / 1e3).toFixed(Math.max(0, -Math.floor(Math.log10(step / 1e3))))}k`;
  const decimals = Math.max(0, -Math.floor(Math.log10(step)));
  return (v) => v.toFixed(decimals);
}

// The metrics present in any job's curve, in first-seen order.
export function curveMetrics(jobs) {
  const seen = [];
  for (const job of jobs) for (const row of job.curve || []) for (const [k, v] of Object.entries(row)) {
    if (!SKIP.has(k) && typeof v === "number" && !seen.includes(k)) seen.push(k);
  }
  return seen;
}

// One chart: metric against step, a polyline per job that has it.
export function lineChart(metric, jobs, { width = 520, height = 240 } = {}) {
  const pad = { left: 52, right: 22, top: 28, bottom: 34 }; // right: room for the last step label
  const series = jobs
    .map((job, i) => ({ job, color: PALETTE[i % PALETTE.length],
      points: (job.curve || []).filter((r) => typeof r[metric] === "number" && typeof r.step === "number").map((r) => [r.step, r[metric]]) }))
    .filter((x) => x.points.length);
  const svg = s("svg", { viewBox: `0 0 ${width} ${height}`, class: "chart", role: "img", "aria-label": `${metric} against training steps` });
  svg.append(s("text", { x: pad.left, y: 15, class: "chart-title" }, metric.replace(/_/g, " ")));
  if (!series.length) return svg;
  const xs = series.flatMap((x) => x.points.map((p) => p[0]));
  const ys = series.flatMap((x) => x.points.map((p) => p[1]));
  let [x0, x1, y0, y1] = [Math.min(...xs), Math.max(...xs), Math.min(...ys), Math.max(...ys)];
  if (x1 === x0) x1 = x0 + 1;
  if (y1 === y0) { y0 -= 0.5; y1 += 0.5; }
  const X = (v) => pad.left + ((v - x0) / (x1 - x0)) * (width - pad.left - pad.right);
  const Y = (v) => height - pad.bottom - ((v - y0) / (y1 - y0)) * (height - pad.top - pad.bottom);
  const yTicks = ticks(y0, y1);
  const yLabel = labeller(yTicks);
  for (const t of yTicks) {
    svg.append(s("line", { x1: pad.left, x2: width - pad.right, y1: Y(t), y2: Y(t), class: "grid" }));
    svg.append(s("text", { x: pad.left - 6, y: Y(t) + 4, class: "tick", "text-anchor": "end" }, yLabel(t)));
  }
  const xTicks = ticks(x0, x1);
  const xLabel = labeller(xTicks);
  for (const t of xTicks) {
    svg.append(s("text", { x: X(t), y: height - pad.bottom + 16, class: "tick", "text-anchor": "middle" }, xLabel(t)));
  }
  svg.append(s("text", { x: (pad.left + width - pad.right) / 2, y: height - 4, class: "tick", "text-anchor": "middle" }, "steps"));
  for (const { job, color, points } of series) {
    const line = s("polyline", { points: points.map(([x, y]) => `${X(x).toFixed(1)},${Y(y).toFixed(1)}`).join(" "), fill: "none", stroke: color, "stroke-width": 2 });
    line.append(s("title", {}, job.policies.join(", ") || job.job));
    svg.append(line);
  }
  return svg;
}

export function legend(jobs) {
  const ul = document.createElement("ul");
  ul.className = "legend";
  jobs.forEach((job, i) => {
    if (!(job.curve || []).length) return;
    const li = document.createElement("li");
    const sw = document.createElement("span");
    sw.className = "swatch";
    sw.style.background = PALETTE[i % PALETTE.length];
    li.append(sw, document.createTextNode(`${job.policies.join(", ") || job.policy_type || job.kind} (${job.object || "pooled"}, ${job.job.slice(0, 10)})`));
    ul.append(li);
  });
  return ul;
}
