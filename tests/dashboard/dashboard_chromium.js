#!/usr/bin/env node
// The dashboard in headless Chromium (issue 16), end to end: ntrfc-lab (the 1P board and its
// laboratory, telemetry to the dashboard), ntrfc-station (the paper's profile, its control socket)
// and tools/dashboard/server.js (recording MCAP). The page loads during the run; the test reads
// the plotted steady force (the mean over the last second of the plot's own F_M column) and
// compares it with the sim's v/K_F and with the board's own mean; presses E-STOP on the page and
// sees the supervisor's stop arrive in the telemetry; takes a screenshot; and reads the MCAP file
// back: the telemetry channel holds the records and the operator channel the button press.
//
//   dashboard_chromium.js NTRFC_LAB NTRFC_STATION SOURCE_DIR OUT_DIR
"use strict";

const { spawn } = require("node:child_process");
const fs = require("node:fs");
const path = require("node:path");
const { createRequire } = require("node:module");

const [lab, station, src, out] = process.argv.slice(2);
const dash = path.join(src, "tools", "dashboard");
const dashRequire = createRequire(path.join(dash, "package.json"));
const { chromium } = dashRequire("playwright-core");
const { McapIndexedReader } = dashRequire("@mcap/core");

const cfg = path.join(src, "board/merlin-linux/config/1p_desk.toml");
const ports = { board: 49421, station: 49422, control: 49423, telemetry: 9881, http: 18081 };
const link = [`--master.key_file=${path.join(src, "tests/data/master_test.key")}`, `--master.local_port=${ports.board}`,
  `--master.station_port=${ports.station}`];
fs.mkdirSync(out, { recursive: true });
const tokenFile = path.join(out, "dashboard.token");
const mcap = path.join(out, "dashboard_run.mcap");
const shot = path.join(out, "dashboard.png");
for (const f of [tokenFile, mcap, shot]) fs.rmSync(f, { force: true });

const failures = [];
function check(ok, what) {
  console.log(`${ok ? "ok  " : "FAIL"} ${what}`);
  if (!ok) failures.push(what);
}
const sleep = (ms) => new Promise((r) => setTimeout(r, ms));
function run(bin, args) {
  const p = spawn(bin, args, { stdio: ["ignore", "pipe", "pipe"] });
  p.out = "";
  p.stdout.on("data", (d) => (p.out += d));
  p.stderr.on("data", (d) => process.stderr.write(d));
  p.done = new Promise((r) => p.on("exit", (code) => r(code)));
  return p;
}

async function main() {
  const server = run(process.execPath, [path.join(dash, "server.js"), "--http-port", String(ports.http), "--telemetry-port",
    String(ports.telemetry), "--station-control", `127.0.0.1:${ports.control}`, "--token-file", tokenFile, "--record", mcap]);
  for (let i = 0; i < 100 && !server.out.includes("open http"); ++i) await sleep(50);  // listening before the board sends
  const board = run(lab, ["--board", cfg, "--scenario", path.join(src, "host-sim/scenarios/1p_paper.toml"), "--station=external",
    "--duration", "7", "--json", `--telemetry.port=${ports.telemetry}`, ...link]);
  await sleep(200);
  const st = run(station, ["--board", cfg, `--input=scripted:${path.join(src, "tools/station/profiles/1p_paper.toml")}`,
    "--duration", "7.5", "--json", "--control-port", String(ports.control), "--token-file", tokenFile, ...link]);
  for (let i = 0; i < 50 && !fs.existsSync(tokenFile); ++i) await sleep(100);
  const token = fs.readFileSync(tokenFile, "utf8").trim();

  const browser = await chromium.launch({ executablePath: "/usr/bin/chromium", headless: true, args: ["--no-sandbox"] });
  let plotted = null, estopSeen = null, refused = null;
  try {
    const page = await browser.newPage({ viewport: { width: 1600, height: 720 } });
    // First without the token: the button is refused on the page, nothing is sent.
    await page.goto(`http://127.0.0.1:${ports.http}/`);
    await page.click("#estop");
    refused = await page.textContent("#reply");
    await page.goto(`http://127.0.0.1:${ports.http}/?token=${token}`);
    // Until 5 s into the run: the contact settled at about 2.8 s.
    await page.waitForFunction(() => window.ntrfc.last() && window.ntrfc.last().t > 5, null, { timeout: 15000 });
    plotted = await page.evaluate(() => {
      const d = window.ntrfc.plotted();  // [t, F_M x, y, z, v/K_F x, y, z] as uPlot holds them
      const n = d[0].length, t1 = d[0][n - 1];
      let s = 0, r = 0, k = 0;
      for (let i = n - 1; i >= 0 && d[0][i] > t1 - 1; --i) s += d[1][i], r += d[4][i], ++k;
      return { F: s / k, ref: r / k, samples: k, t: t1, readout: document.getElementById("mean-F_M-x").textContent,
        supervisor: document.getElementById("supervisor").textContent };
    });
    await page.screenshot({ path: shot });
    await page.click("#estop");
    await page.waitForFunction(() => document.getElementById("supervisor").textContent === "emergency stop", null, { timeout: 3000 })
      .then(() => (estopSeen = true), () => (estopSeen = false));
    estopSeen = estopSeen && { reply: await page.textContent("#reply"), t: await page.evaluate(() => window.ntrfc.last().t) };
  } finally {
    await browser.close();
  }
  const codes = [await board.done, await st.done];
  server.kill("SIGTERM");
  await server.done;
  const r = JSON.parse(board.out), s = JSON.parse(st.out);
  console.log("lab:", board.out.trim());
  console.log("station:", st.out.trim());
  console.log("page:", JSON.stringify(plotted), JSON.stringify(estopSeen));
  const expected = r.F_expected;  // xdot_C / K_F, the sim's
  check(refused && refused.includes("no token"), `without the token the page refuses: "${refused}"`);
  check(plotted.supervisor === "enabled" && plotted.samples >= 90, `the page plotted ${plotted.samples} records in the last second, supervisor ${plotted.supervisor}`);
  check(Math.abs(plotted.F - expected) <= 0.01 * Math.abs(expected), `plotted steady force ${plotted.F.toFixed(4)} N within 1% of v/K_F ${expected.toFixed(4)} N`);
  check(Math.abs(plotted.ref - expected) < 1e-6, `the plotted reference is v/K_F: ${plotted.ref}`);
  check(Math.abs(plotted.F - r.F_M_mean_last_500) <= 0.01 * Math.abs(expected), `and within 1% of the board's own mean ${r.F_M_mean_last_500.toFixed(4)} N`);
  check(Number(plotted.readout) === Number(plotted.F.toFixed(4)), `the readout shows it: ${plotted.readout}`);
  check(estopSeen && estopSeen.reply === "estop: ok estop", `E-STOP on the page: the station answered "${estopSeen && estopSeen.reply}"`);
  check(estopSeen && r.supervisor === "emergency stop" && r.supervisor_reason === "emergency stop input",
    `the supervisor stopped (telemetry and the board agree): ${r.supervisor} (${r.supervisor_reason})`);
  check(s.control_accepted === 1 && s.estops === 1, "the station took one e-stop from the control socket");
  check(fs.statSync(shot).size > 20000, `screenshot ${shot}`);
  check(codes[1] === 0, `ntrfc-station exit status ${codes[1]}`);

  // The MCAP file as Foxglove reads it: the summary, the channels, the messages.
  const fd = await fs.promises.open(mcap, "r");
  const readable = {
    size: async () => BigInt((await fd.stat()).size),
    read: async (offset, length) => {
      const b = Buffer.alloc(Number(length));
      await fd.read(b, 0, Number(length), Number(offset));
      return b;
    },
  };
  const reader = await McapIndexedReader.Initialize({ readable });
  const topics = new Map([...reader.channelsById.values()].map((c) => [c.id, c.topic]));
  let telemetry = 0, ops = [], lastT = 0;
  for await (const m of reader.readMessages()) {
    const obj = JSON.parse(Buffer.from(m.data).toString("utf8"));
    if (topics.get(m.channelId) === "/ntrfc/telemetry") ++telemetry, (lastT = Math.max(lastT, obj.t));
    else ops.push(obj);
  }
  await fd.close();
  check([...topics.values()].sort().join(",") === "/ntrfc/operator,/ntrfc/telemetry", `MCAP channels ${[...topics.values()]}`);
  check(telemetry === r.telemetry_sent && telemetry >= 600, `MCAP: ${telemetry} telemetry messages, the board sent ${r.telemetry_sent}`);
  check(ops.length === 1 && ops[0].action === "estop" && ops[0].reply === "ok estop", `MCAP operator channel: ${JSON.stringify(ops)}`);
  process.exit(failures.length ? 1 : 0);
}
main().catch((e) => {
  console.error(e);
  process.exit(1);
});
