// Interactive figures of the HTML report, offline: each figure's data is
// figures/<name>.js (the same series as its SVG and CSV, written by the
// report crate), loaded when its button is pressed and drawn with uPlot
// (report/uPlot.iife.min.js, MIT, vendored). Drag across a panel to zoom
// its time (x) axis, the wheel to zoom about the cursor, shift-drag to pan,
// double-click to reset; values follow the cursor in the legend; a click on
// a legend entry hides or shows its series. Stacked panels share the x axis.
"use strict";
window.ROLLER_FIGURES = window.ROLLER_FIGURES || {};
window.ROLLER_CHARTS = {};
const ROLLER_PALETTE = ["#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#17becf", "#7f7f7f"];
const ROLLER_MARKERS = ["Markers", "SmallMarkers", "Rings", "Squares", "Triangles"];

function rollerLoad(name) {
  return new Promise((resolve, reject) => {
    if (window.ROLLER_FIGURES[name]) return resolve(window.ROLLER_FIGURES[name]);
    const s = document.createElement("script");
    s.src = "../figures/" + name + ".js";
    s.onload = () => resolve(window.ROLLER_FIGURES[name]);
    s.onerror = () => reject(new Error("cannot load " + s.src));
    document.head.appendChild(s);
  });
}

function rollerColor(i, s) {
  if (s.style === "Rings") return "#000";
  return s.color == null ? ROLLER_PALETTE[i % 6] : ROLLER_PALETTE[s.color % ROLLER_PALETTE.length];
}

function rollerLabel(s, i) {
  const label = s.label || "series " + (i + 1);
  if (s.origin === "EmulatedMeasurement") return label + " (EMULATED recording)";
  if (s.origin === "Measured") return label + " (measured)";
  return label;
}

function rollerPanelCount(F) {
  return Math.max(1 + (F.panel_y_labels || []).length, ...F.series.map((s) => (s.panel || 0) + 1));
}

// A marker's shape and size in CSS pixels, as the SVG draws it (figure.rs,
// draw_series_of): radius or half side, and whether it is filled.
const ROLLER_SHAPES = {
  Markers: { shape: "circle", r: 4, fill: true },
  SmallMarkers: { shape: "circle", r: 2, fill: true },
  Rings: { shape: "circle", r: 7, fill: false },
  Squares: { shape: "square", r: 4, fill: false },
  Triangles: { shape: "triangle", r: 5, fill: true },
  LineWithMarkers: { shape: "circle", r: 3, fill: true },
};

// uPlot draws its own points only where they are sparse along x, and not
// at all in its facet mode (mode 2, which these figures use): a marker
// series is drawn as a path of shapes instead, one per point, so that it
// reaches the canvas and hides with its legend entry.
function rollerMarkerPaths(style, withLine) {
  const m = ROLLER_SHAPES[style];
  const line = withLine ? uPlot.paths.linear() : null;
  return (u, si, i0, i1) => {
    const [xs, ys] = u.data[si];
    const shapes = new Path2D();
    const r = m.r * uPlot.pxRatio;
    for (let k = 0; k < xs.length; k++) {
      const x = u.valToPos(xs[k], "x", true);
      const y = u.valToPos(ys[k], u.series[si].scale || "y", true);
      if (!Number.isFinite(x) || !Number.isFinite(y)) continue;
      if (m.shape === "circle") {
        shapes.moveTo(x + r, y);
        shapes.arc(x, y, r, 0, 2 * Math.PI);
      } else if (m.shape === "square") {
        shapes.rect(x - r, y - r, 2 * r, 2 * r);
      } else {
        shapes.moveTo(x, y - r);
        shapes.lineTo(x + 0.866 * r, y + 0.5 * r);
        shapes.lineTo(x - 0.866 * r, y + 0.5 * r);
        shapes.closePath();
      }
    }
    if (line) {
      const p = line(u, si, i0, i1);
      return { ...p, fill: shapes };
    }
    return m.fill ? { fill: shapes } : { stroke: shapes };
  };
}

// The padded extent of the data on a logarithmic axis, as the SVG's
// (figure.rs, bounds): uPlot's own range would stretch to whole decades.
function rollerLogRange(u, min, max) {
  if (min == null || max == null || !(min > 0) || !(max > 0)) return [min, max];
  if (max <= min) return [min / 10, max * 10];
  const pad = Math.pow(max / min, 0.05);
  return [min / pad, max * pad];
}

// Separate segments, one per pair of consecutive points (figure.rs,
// Style::Segments): intervals, or separators.
function rollerSegmentPaths(u, si) {
  const [xs, ys] = u.data[si];
  const path = new Path2D();
  for (let k = 0; k + 1 < xs.length; k += 2) {
    path.moveTo(u.valToPos(xs[k], "x", true), u.valToPos(ys[k], "y", true));
    path.lineTo(u.valToPos(xs[k + 1], "x", true), u.valToPos(ys[k + 1], "y", true));
  }
  return { stroke: path };
}

function rollerSeriesOf(F, p) {
  const data = [null];
  const series = [{}];
  F.series.forEach((s, i) => {
    if ((s.panel || 0) !== p) return;
    const pts = s.points.filter(([x, y]) => Number.isFinite(x) && Number.isFinite(y) && (!F.log_x || x > 0) && (!F.log_y || y > 0));
    data.push([pts.map((q) => q[0]), pts.map((q) => q[1])]);
    const c = rollerColor(i, s);
    const markers = ROLLER_MARKERS.includes(s.style);
    // Rings and squares are drawn hollow, so that a point under them shows.
    const hollow = markers && !ROLLER_SHAPES[s.style].fill;
    series.push({
      // As the SVG's legend says it (figure.rs, legend_label): an emulated
      // recording is labelled as one wherever a reader sees it.
      label: rollerLabel(s, i),
      stroke: c,
      fill: markers && !hollow ? c : s.style === "LineWithMarkers" ? c : undefined,
      width: hollow ? 2 : markers ? 0 : 1.5,
      dash: s.style === "Dashed" ? [6, 4] : undefined,
      paths: markers
        ? rollerMarkerPaths(s.style, false)
        : s.style === "LineWithMarkers"
          ? rollerMarkerPaths(s.style, true)
          : s.style === "Segments"
            ? rollerSegmentPaths
            : uPlot.paths.linear(),
      points: { show: false },
      facets: [{ scale: "x", auto: true, sorted: 0 }, { scale: "y", auto: true }],
    });
  });
  return { data, series };
}

// The y axis of a figure whose y positions 1, 2, ... are categories (the
// inputs of a tornado chart): ticks at the categories, named.
function rollerYAxis(F, label) {
  const cats = F.y_categories || [];
  if (cats.length === 0) return { label, size: 70 };
  return {
    label,
    size: 170,
    splits: () => cats.map((_, k) => k + 1),
    values: (u, splits) => splits.map((v) => cats[Math.round(v) - 1] || ""),
  };
}

function rollerYScale(F) {
  const cats = F.y_categories || [];
  if (cats.length > 0) return { range: () => [0.5, cats.length + 0.5] };
  return F.log_y ? { distr: 3, range: rollerLogRange } : { distr: 1 };
}

function rollerBuild(name, F, host) {
  host.innerHTML = "";
  const panels = rollerPanelCount(F);
  const width = Math.max(320, Math.min(host.clientWidth || 900, 1060));
  const charts = [];
  let syncing = false;
  // The x range the reader chose, kept when a series is hidden or shown
  // (uPlot would otherwise rescale x to the data of the visible series).
  let chosen = null;
  const syncX = (u) => {
    if (syncing) return;
    syncing = true;
    chosen = { min: u.scales.x.min, max: u.scales.x.max };
    for (const o of charts) if (o !== u) o.setScale("x", chosen);
    syncing = false;
  };
  const keepX = (u) => {
    if (!chosen) return;
    syncing = true;
    u.setScale("x", chosen);
    syncing = false;
  };
  for (let p = 0; p < panels; p++) {
    const { data, series } = rollerSeriesOf(F, p);
    const ylabel = p === 0 ? F.y_label : (F.panel_y_labels || [])[p - 1] || "";
    const opts = {
      mode: 2,
      width,
      height: panels > 1 ? 240 : 340,
      title: p === 0 ? F.title : "",
      scales: { x: F.log_x ? { time: false, distr: 3, range: rollerLogRange } : { time: false, distr: 1 }, y: rollerYScale(F) },
      axes: [{ label: p === panels - 1 ? F.x_label : "" }, rollerYAxis(F, ylabel)],
      series,
      cursor: { drag: { x: true, y: false, setScale: true } },
      hooks: { setScale: [(u, key) => key === "x" && syncX(u)], setSeries: [(u) => keepX(u)] },
    };
    const div = document.createElement("div");
    host.appendChild(div);
    const u = new uPlot(opts, data, div);
    rollerWheelAndPan(u);
    rollerAnimate(u, F, p, data);
    charts.push(u);
  }
  window.ROLLER_CHARTS[name] = charts;
  return charts;
}

// A figure whose series move (mode shapes: figure.rs, Series::motion)
// swings them through a period every two seconds, rest +- motion, on
// scales fixed to the full swing; a button under it stops and restarts.
function rollerAnimate(u, F, p, data) {
  const moving = [];
  F.series.filter((s) => (s.panel || 0) === p).forEach((s, k) => {
    if (s.motion && s.motion.length === s.points.length && data[k + 1][0].length === s.points.length) moving.push([k + 1, s]);
  });
  if (moving.length === 0) return;
  let lo = [Infinity, Infinity], hi = [-Infinity, -Infinity];
  for (const [, s] of moving) {
    s.points.forEach(([x, y], i) => {
      const [dx, dy] = s.motion[i];
      for (const c of [-1, 1]) {
        const px = x - dx + c * dx, py = y - dy + c * dy;
        lo = [Math.min(lo[0], px), Math.min(lo[1], py)];
        hi = [Math.max(hi[0], px), Math.max(hi[1], py)];
      }
    });
  }
  const pad = (a, b) => 0.05 * (b - a || 1);
  u.batch(() => {
    u.setScale("x", { min: lo[0] - pad(lo[0], hi[0]), max: hi[0] + pad(lo[0], hi[0]) });
    u.setScale("y", { min: lo[1] - pad(lo[1], hi[1]), max: hi[1] + pad(lo[1], hi[1]) });
  });
  let running = true;
  const frame = (t) => {
    if (!running || !document.body.contains(u.root)) return;
    const c = Math.cos((2 * Math.PI * t) / 2000);
    const next = data.slice();
    for (const [k, s] of moving) {
      next[k] = [s.points.map(([x], i) => x - s.motion[i][0] * (1 - c)), s.points.map(([, y], i) => y - s.motion[i][1] * (1 - c))];
    }
    u.setData(next, false);
    u.redraw(true, false);
    requestAnimationFrame(frame);
  };
  requestAnimationFrame(frame);
  const b = document.createElement("button");
  b.className = "animation";
  b.textContent = "stop the animation";
  b.addEventListener("click", () => {
    running = !running;
    b.textContent = running ? "stop the animation" : "animate the mode shapes";
    if (running) requestAnimationFrame(frame);
  });
  u.root.after(b);
}

// Wheel: zoom x about the cursor; shift-drag: pan x. (Linear x only: a
// logarithmic axis zooms by dragging.)
function rollerWheelAndPan(u) {
  const over = u.over;
  over.addEventListener("wheel", (e) => {
    if (u.scales.x.distr === 3) return;
    e.preventDefault();
    const { min, max } = u.scales.x;
    const at = u.posToVal(e.offsetX, "x");
    const k = e.deltaY < 0 ? 0.8 : 1.25;
    u.setScale("x", { min: at - (at - min) * k, max: at + (max - at) * k });
  }, { passive: false });
  let pan = null;
  over.addEventListener("mousedown", (e) => {
    if (!e.shiftKey || u.scales.x.distr === 3) return;
    e.stopPropagation();
    pan = { x: e.clientX, min: u.scales.x.min, max: u.scales.x.max };
  }, true);
  window.addEventListener("mousemove", (e) => {
    if (!pan) return;
    const dx = ((e.clientX - pan.x) / u.over.clientWidth) * (pan.max - pan.min);
    u.setScale("x", { min: pan.min - dx, max: pan.max - dx });
  });
  window.addEventListener("mouseup", () => { pan = null; });
}

document.addEventListener("click", (e) => {
  const b = e.target.closest("button.interactive");
  if (!b) return;
  const name = b.dataset.figure;
  const host = document.getElementById("chart-" + name);
  b.disabled = true;
  rollerLoad(name)
    .then((F) => {
      rollerBuild(name, F, host);
      b.textContent = "interactive (drag to zoom, shift-drag to pan, wheel, double-click to reset; click a legend entry to hide it)";
    })
    .catch((err) => {
      console.error(err.message);
      b.disabled = false;
    });
});

// The check tables' filters: by verdict (failing, passing, on emulated
// data, inputs, context) and, in the table of all checks, by section.
function rollerFilter(details) {
  const verdict = details.querySelector("select.filter-verdict")?.value || "";
  const section = details.querySelector("select.filter-section")?.value || "";
  for (const tr of details.querySelectorAll("table.checks tr[data-verdict]")) {
    const d = tr.dataset;
    const byVerdict =
      verdict === "" ||
      (verdict === "emulated" ? d.emulated === "true" : verdict === "input" ? d.role === "input" : d.verdict === verdict && (verdict !== "pass" || d.role !== "input"));
    const bySection = section === "" || d.section === section;
    tr.hidden = !(byVerdict && bySection);
  }
}
document.addEventListener("change", (e) => {
  const details = e.target.closest("details.checks");
  if (details && e.target.matches("select.filter-verdict, select.filter-section")) rollerFilter(details);
});

// A table or figure wider than the screen scrolls inside itself; a cue
// above it says so. Checked when the page loads, when the window changes
// width, and when a folded block opens (a closed one has no width).
function rollerCues() {
  for (const el of document.querySelectorAll("table, .figscroll")) {
    const wide = el.offsetParent !== null && el.scrollWidth > el.clientWidth + 1;
    const cue = el.previousElementSibling?.classList.contains("scroll-cue") ? el.previousElementSibling : null;
    if (wide && !cue) {
      const c = document.createElement("div");
      c.className = "scroll-cue";
      c.textContent = el.tagName === "TABLE"
        ? "⇆ this table scrolls sideways; its first column stays in view"
        : "⇆ this figure scrolls sideways: shown at a size where its text stays readable";
      el.before(c);
    } else if (!wide && cue) {
      cue.remove();
    }
    el.classList.toggle("scrolls", wide);
  }
}
document.addEventListener("DOMContentLoaded", rollerCues);
window.addEventListener("resize", rollerCues);
document.addEventListener("toggle", rollerCues, true);
