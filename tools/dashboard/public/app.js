// The dashboard's page: the records from the server's WebSocket into three uPlot charts (the
// last 10 s), the readouts, and the e-stop / reset buttons (the token from the page's URL).
"use strict";

const WINDOW_S = 10;
const AXES = ["x", "y", "z"];
const COLORS = ["#c62828", "#2e7d32", "#1565c0"];
const STATES = ["disabled", "enabling", "enabled", "holding", "fault", "emergency stop"];
const token = new URLSearchParams(location.search).get("token") || "";

// Columns: t, then per series.
const force = { t: [], F: [[], [], []], ref: [[], [], []] };
const rate = { t: [], v: [[], [], []] };
const state = { t: [], s: [] };
let last = null;

function chart(el, series, yLabel, extra = {}) {
  const width = Math.min(760, Math.max(420, window.innerWidth / 2 - 60));
  return new uPlot({
    width, height: 250, series: [{ label: "t (s)" }, ...series],
    axes: [{ label: "t (s)" }, { label: yLabel, size: 60 }],
    scales: { x: { time: false } }, legend: { live: false }, ...extra,
  }, [[]], document.getElementById(el));
}

const forcePlot = chart("plot-force", [
  ...AXES.map((a, i) => ({ label: `F_M ${a}`, stroke: COLORS[i], width: 2 })),
  ...AXES.map((a, i) => ({ label: `v/K_F ${a}`, stroke: COLORS[i], dash: [6, 4], width: 1 })),
], "N");
const ratePlot = chart("plot-rate", AXES.map((a, i) => ({ label: `xdot_C ${a}`, stroke: COLORS[i], width: 2 })), "m/s");
const statePlot = chart("plot-state", [{ label: "state", stroke: "#6a1b9a", width: 2, paths: uPlot.paths.stepped({ align: 1 }) }], "", {
  axes: [{ label: "t (s)" }, { size: 110, values: (u, v) => v.map((k) => STATES[k] ?? "") , incrs: [1] }],
  scales: { x: { time: false }, y: { range: [0, 5] } },
});

function trim(cols, t) {
  let k = 0;
  while (k < cols.t.length && cols.t[k] < t - WINDOW_S) ++k;
  if (!k) return;
  for (const key of Object.keys(cols)) {
    if (Array.isArray(cols[key][0])) cols[key].forEach((c) => c.splice(0, k));
    else cols[key].splice(0, k);
  }
}

function add(r) {
  if (last && r.t <= last.t) {
    // A record already plotted (the history a new page gets overlaps the next batch): skip it.
    // Time running back by more than a second is a new run: start the plots again.
    if (last.t - r.t < 1.0) return;
    for (const c of [force, rate, state]) for (const key of Object.keys(c)) {
      if (Array.isArray(c[key][0])) c[key].forEach((a) => (a.length = 0)); else c[key].length = 0;
    }
  }
  last = r;
  force.t.push(r.t);
  rate.t.push(r.t);
  state.t.push(r.t);
  AXES.forEach((a, i) => {
    force.F[i].push(r.F_M && a in r.F_M ? r.F_M[a] : null);
    force.ref[i].push(r.F_ref && a in r.F_ref ? r.F_ref[a] : null);
    rate.v[i].push(r.xdot_C && a in r.xdot_C ? r.xdot_C[a] : null);
  });
  state.s.push(r.supervisor_code);
  for (const c of [force, rate, state]) trim(c, r.t);
}

function mean(t, col, seconds) {
  const t1 = t[t.length - 1];
  let s = 0, n = 0;
  for (let k = t.length - 1; k >= 0 && t[k] > t1 - seconds; --k) if (col[k] !== null) s += col[k], ++n;
  return n ? s / n : null;
}

function render() {
  if (!last) return;
  forcePlot.setData([force.t, ...force.F, ...force.ref]);
  ratePlot.setData([rate.t, ...rate.v]);
  statePlot.setData([state.t, state.s]);
  const sup = document.getElementById("supervisor");
  sup.textContent = last.supervisor;
  sup.className = "badge " + (last.supervisor === "enabled" ? "enabled" : last.supervisor_code >= 4 ? "stopped" : "waiting");
  const ph = document.getElementById("phase");
  ph.textContent = last.phase;
  ph.className = "badge " + (last.phase === "running" ? "enabled" : last.phase === "fault" ? "stopped" : "waiting");
  document.getElementById("reason").textContent = last.reason;
  document.getElementById("t").textContent = last.t.toFixed(2);
  document.getElementById("overruns").textContent = last.overruns;
  document.getElementById("dropped").textContent = last.dropped;
  document.getElementById("sigma_min").textContent = last.sigma_min === null ? "-" : Number(last.sigma_min).toPrecision(4);
  document.getElementById("bus_load").textContent =
    Object.entries(last.bus_load || {}).map(([b, l]) => `${b} ${(100 * l).toFixed(1)}%`).join(", ") || "-";
  AXES.forEach((a, i) => {
    const f = mean(force.t, force.F[i], 1), r = mean(force.t, force.ref[i], 1);
    document.getElementById(`mean-F_M-${a}`).textContent = f === null ? "-" : f.toFixed(4);
    document.getElementById(`mean-F_ref-${a}`).textContent = r === null ? "-" : r.toFixed(4);
  });
}

let ws;
function connect() {
  ws = new WebSocket(`ws://${location.host}/ws`);
  ws.onmessage = (e) => {
    const m = JSON.parse(e.data);
    if (m.type === "records") {
      m.records.forEach(add);
      render();
    } else if (m.type === "action_reply") {
      document.getElementById("reply").textContent = `${m.action}: ${m.reply}`;
    }
  };
  ws.onclose = () => setTimeout(connect, 1000);
}
connect();

function act(action) {
  if (!token) {
    document.getElementById("reply").textContent = `${action}: no token in the page's address (open the URL the server printed)`;
    return;
  }
  ws.send(JSON.stringify({ type: "action", action, token }));
}
document.getElementById("estop").onclick = () => act("estop");
document.getElementById("reset").onclick = () => act("reset");

// For the tests and the curious: the plotted columns and the mean over the last `s` seconds.
window.ntrfc = { force, rate, state, plotted: () => forcePlot.data, mean, last: () => last };
