#!/usr/bin/env node
// ntrfc's operator dashboard: a local web page with live plots of a board's telemetry (the UDP
// JSON records of hal/include/ntrfc/board/telemetry.hpp: F_M against v/K_F, the
// commanded rates, the supervisor's state), and e-stop / reset buttons that act through
// ntrfc-station's control socket (each action carries the station's token). Each run can be
// recorded as MCAP (JSON channels /ntrfc/telemetry and /ntrfc/operator) that Foxglove opens.
//
//   node server.js [--http-port 8080] [--bind 127.0.0.1] [--telemetry-port 9870]
//                  [--station-control 127.0.0.1:49303] [--token-file FILE] [--record FILE.mcap]
//
// Bound to 127.0.0.1 by default. The page is served only to a Host of 127.0.0.1 or localhost (no
// DNS rebinding), the WebSocket only to the page's own origin, and an action only with the token
// of --token-file (the station writes it; re-read on every action, so a restarted station's new
// token holds). The URL to open, with the token, is printed at start. docs/operator.md.
"use strict";

const dgram = require("node:dgram");
const fs = require("node:fs");
const http = require("node:http");
const path = require("node:path");
const crypto = require("node:crypto");
const { WebSocketServer } = require("ws");
const { McapWriter } = require("@mcap/core");

function usage(why) {
  process.stderr.write(`ntrfc-dashboard: ${why} (node tools/dashboard/server.js --help for usage)\n`);
  process.exit(2);
}

function parseArgs(argv) {
  const o = {
    httpPort: 8080, bind: "127.0.0.1", telemetryPort: 9870, stationControl: "127.0.0.1:49303",
    tokenFile: "", record: "", history: 3000,
  };
  const names = { "--http-port": "httpPort", "--bind": "bind", "--telemetry-port": "telemetryPort",
    "--station-control": "stationControl", "--token-file": "tokenFile", "--record": "record" };
  for (let i = 0; i < argv.length; ++i) {
    let [k, v] = argv[i].split(/=(.*)/s);
    if (k === "--help") {
      process.stdout.write(fs.readFileSync(__filename, "utf8").split("\n").slice(1, 15).map((l) => l.replace(/^\/\/ ?/, "")).join("\n") + "\n");
      process.exit(0);
    }
    if (!(k in names)) usage(`${k}: not an option`);
    if (v === undefined) v = argv[++i];
    if (v === undefined) usage(`${k}: needs a value`);
    o[names[k]] = v;
  }
  for (const k of ["httpPort", "telemetryPort"]) {
    const n = Number(o[k]);
    if (!Number.isInteger(n) || n < 1 || n > 65535) usage(`--${k === "httpPort" ? "http-port" : "telemetry-port"}: "${o[k]}" is not a port (1 to 65535)`);
    o[k] = n;
  }
  const m = /^(\d+\.\d+\.\d+\.\d+):(\d+)$/.exec(o.stationControl);
  if (!m || Number(m[2]) < 1 || Number(m[2]) > 65535) usage(`--station-control: "${o.stationControl}" is not ADDRESS:PORT`);
  o.control = { address: m[1], port: Number(m[2]) };
  if (!/^\d+\.\d+\.\d+\.\d+$/.test(o.bind)) usage(`--bind: "${o.bind}" is not a dotted IPv4 address`);
  return o;
}

const opt = parseArgs(process.argv.slice(2));
const publicDir = path.join(__dirname, "public");
const uplotDir = path.join(__dirname, "node_modules", "uplot", "dist");
const files = {
  "/": [path.join(publicDir, "index.html"), "text/html; charset=utf-8"],
  "/app.js": [path.join(publicDir, "app.js"), "text/javascript; charset=utf-8"],
  "/uPlot.iife.min.js": [path.join(uplotDir, "uPlot.iife.min.js"), "text/javascript; charset=utf-8"],
  "/uPlot.min.css": [path.join(uplotDir, "uPlot.min.css"), "text/css; charset=utf-8"],
};
const allowedHosts = new Set([`127.0.0.1:${opt.httpPort}`, `localhost:${opt.httpPort}`, `${opt.bind}:${opt.httpPort}`]);

function readToken() {
  if (!opt.tokenFile) return "";
  try {
    return fs.readFileSync(opt.tokenFile, "utf8").trim();
  } catch {
    return "";
  }
}

// ---- MCAP recording ------------------------------------------------------------------------

let recorder = null;
async function startRecording(file) {
  let fd;
  try {
    fd = fs.openSync(file, "w");
  } catch (e) {
    process.stderr.write(`ntrfc-dashboard: --record: ${file}: cannot write: ${e.code}\n`);
    process.exit(1);
  }
  let pos = 0n;
  const writable = {
    position: () => pos,
    write: async (buf) => {
      fs.writeSync(fd, buf);
      pos += BigInt(buf.byteLength);
    },
  };
  const writer = new McapWriter({ writable, useChunks: true, chunkSize: 256 * 1024 });
  await writer.start({ profile: "", library: "ntrfc-dashboard" });
  const enc = new TextEncoder();
  const schema = await writer.registerSchema({
    name: "ntrfc.Telemetry", encoding: "jsonschema",
    data: enc.encode(JSON.stringify({ type: "object", title: "ntrfc board telemetry (docs/operator.md)",
      properties: { t: { type: "number" }, tick: { type: "integer" }, F_M: { type: "object" }, F_ref: { type: "object" },
        xdot_C: { type: "object" }, supervisor: { type: "string" }, phase: { type: "string" } } })),
  });
  const opSchema = await writer.registerSchema({
    name: "ntrfc.OperatorAction", encoding: "jsonschema",
    data: enc.encode(JSON.stringify({ type: "object", properties: { action: { type: "string" }, reply: { type: "string" } } })),
  });
  const telemetry = await writer.registerChannel({ topic: "/ntrfc/telemetry", schemaId: schema, messageEncoding: "json", metadata: new Map() });
  const operator = await writer.registerChannel({ topic: "/ntrfc/operator", schemaId: opSchema, messageEncoding: "json", metadata: new Map() });
  const seq = new Map();
  let queue = Promise.resolve();
  recorder = {
    count: 0,
    add(channelId, obj) {
      const now = BigInt(Date.now()) * 1000000n;  // wall-clock ns
      const s = (seq.get(channelId) || 0) + 1;
      seq.set(channelId, s);
      const data = enc.encode(JSON.stringify(obj));
      queue = queue.then(() => writer.addMessage({ channelId, sequence: s, logTime: now, publishTime: now, data }));
      this.count++;
    },
    telemetry, operator,
    async end() {
      await queue;
      await writer.end();
      fs.closeSync(fd);
    },
  };
}

// ---- telemetry in, to the pages --------------------------------------------------------------

const history = [];
let pending = [];
let received = 0, malformed = 0;
const udp = dgram.createSocket("udp4");
udp.on("message", (msg) => {
  let r;
  try {
    r = JSON.parse(msg.toString("utf8"));
  } catch {
    malformed++;
    return;
  }
  if (typeof r !== "object" || r === null || typeof r.t !== "number") {
    malformed++;
    return;
  }
  received++;
  history.push(r);
  if (history.length > opt.history) history.splice(0, history.length - opt.history);
  pending.push(r);
  if (recorder) recorder.add(recorder.telemetry, r);
});
udp.on("error", (e) => {
  process.stderr.write(`ntrfc-dashboard: --telemetry-port ${opt.telemetryPort}: ${e.message}\n`);
  process.exit(1);
});

const server = http.createServer((req, res) => {
  if (!allowedHosts.has(req.headers.host || "")) {
    res.writeHead(403, { "content-type": "text/plain" }).end("ntrfc-dashboard: only 127.0.0.1 or localhost\n");
    return;
  }
  const url = new URL(req.url, `http://${req.headers.host}`);
  const f = files[url.pathname];
  if (req.method !== "GET" || !f) {
    res.writeHead(404, { "content-type": "text/plain" }).end("not found\n");
    return;
  }
  fs.readFile(f[0], (err, data) => {
    if (err) res.writeHead(500, { "content-type": "text/plain" }).end(`${f[0]}: ${err.code}\n`);
    else res.writeHead(200, { "content-type": f[1], "cache-control": "no-store" }).end(data);
  });
});

const wss = new WebSocketServer({
  server, path: "/ws",
  verifyClient: ({ origin, req }) => allowedHosts.has(req.headers.host || "") && [...allowedHosts].some((h) => origin === `http://${h}`),
});
wss.on("connection", (ws) => {
  ws.send(JSON.stringify({ type: "records", records: history }));
  ws.on("message", (data) => {
    let m;
    try {
      m = JSON.parse(data.toString("utf8"));
    } catch {
      return;
    }
    if (m.type === "action") act(ws, String(m.action || ""), String(m.token || ""));
  });
});
setInterval(() => {  // to the pages 20 times a second
  if (!pending.length) return;
  const msg = JSON.stringify({ type: "records", records: pending });
  pending = [];
  for (const c of wss.clients) if (c.readyState === 1) c.send(msg);
}, 50);

// ---- the buttons, through the station's control socket ----------------------------------------

function act(ws, action, token) {
  const reply = (text) => {
    ws.send(JSON.stringify({ type: "action_reply", action, reply: text }));
    if (recorder) recorder.add(recorder.operator, { action, reply: text });
  };
  if (!["estop", "release", "reset"].includes(action)) return reply(`refused: unknown action "${action}"`);
  const expected = readToken();
  if (!expected) return reply("refused: no station token (is ntrfc-station running with --control-port and --token-file?)");
  const a = Buffer.from(token), b = Buffer.from(expected);
  if (a.length !== b.length || !crypto.timingSafeEqual(a, b)) return reply("refused: bad token");
  const sock = dgram.createSocket("udp4");
  const timer = setTimeout(() => {
    sock.close();
    reply("refused: the station did not answer");
  }, 1000);
  sock.on("message", (msg) => {
    clearTimeout(timer);
    sock.close();
    reply(msg.toString("utf8"));
  });
  sock.send(`${expected} ${action}`, opt.control.port, opt.control.address);
}

// ---- start and stop -------------------------------------------------------------------------

async function main() {
  if (opt.record) await startRecording(opt.record);
  udp.bind(opt.telemetryPort, opt.bind);
  server.on("error", (e) => {
    process.stderr.write(`ntrfc-dashboard: --http-port ${opt.httpPort}: ${e.message}\n`);
    process.exit(1);
  });
  server.listen(opt.httpPort, opt.bind, () => {
    const token = readToken();
    process.stdout.write(`ntrfc-dashboard: telemetry on udp ${opt.bind}:${opt.telemetryPort}, station control ${opt.stationControl}` +
      `${opt.record ? `, recording ${opt.record}` : ""}\nntrfc-dashboard: open http://127.0.0.1:${opt.httpPort}/${token ? `?token=${token}` : ""}\n`);
  });
}

let stopping = false;
async function stop() {
  if (stopping) return;
  stopping = true;
  udp.close();
  for (const c of wss.clients) c.terminate();
  server.close();
  if (recorder) await recorder.end();
  process.stdout.write(`ntrfc-dashboard: ${received} records received, ${malformed} malformed${recorder ? `, ${recorder.count} messages recorded` : ""}\n`);
  process.exit(0);
}
process.on("SIGINT", stop);
process.on("SIGTERM", stop);
main();
