// Connects to morsim's live view with @foxglove/ws-protocol's FoxgloveClient,
// the client library Lichtblick's Foxglove WebSocket player is built on, and
// does what a user does in the app: list channels and services, subscribe
// (Raw Messages / 3D panels), call a service (Call Service panel) and publish
// into an actuator (Publish / Teleop panels). Prints one JSON object.
// Usage: node foxglove_ws_client.mjs ws://127.0.0.1:PORT POSE_TOPIC MOTION_TOPIC
import { createRequire } from "node:module";
import path from "node:path";

const require = createRequire(path.join(process.env.NODE_PATH || process.cwd(), "x.js"));
const { FoxgloveClient } = require("@foxglove/ws-protocol");
const WebSocket = require("ws");

const [url, poseTopic, motionTopic] = process.argv.slice(2);
const out = { channels: [], services: [], statuses: [], errors: [] };
const dec = new TextDecoder(), enc = new TextEncoder();
const timer = setTimeout(() => finish("timed out"), 15000);

const client = new FoxgloveClient({
  ws: new WebSocket(url, [FoxgloveClient.SUPPORTED_SUBPROTOCOL]),
});
const channels = new Map(), services = new Map(), subs = new Map();
let poses = [], phase = "start", motionChannel = null;

function finish(error) {
  clearTimeout(timer);
  if (error) out.errors.push(error);
  out.poses = poses.length;
  out.firstX = poses.length ? poses[0].x : null;
  out.lastX = poses.length ? poses[poses.length - 1].x : null;
  process.stdout.write(JSON.stringify(out) + "\n");
  client.close();
  process.exit(0);
}

client.on("error", (e) => out.errors.push(String(e && e.message || e)));
client.on("serverInfo", (info) => { out.serverInfo = info; });
client.on("status", (s) => out.statuses.push(s));
client.on("advertise", (chs) => {
  for (const c of chs) { channels.set(c.topic, c); out.channels.push(c.topic); }
  if (phase === "start" && channels.has(poseTopic)) {
    phase = "subscribed";
    subs.set(client.subscribe(channels.get(poseTopic).id), poseTopic);
    if (channels.has("/tf")) subs.set(client.subscribe(channels.get("/tf").id), "/tf");
  }
});
client.on("advertiseServices", (svcs) => {
  for (const s of svcs) { services.set(s.name, s); out.services.push(s.name); }
  const list = services.get("simulation/list_robots");
  if (list) client.sendServiceCallRequest({ serviceId: list.id, callId: 1, encoding: "json",
                                             data: enc.encode("{}") });
});
client.on("serviceCallResponse", (r) => {
  out.listRobots = JSON.parse(dec.decode(r.data));
  // Then drive: publish v = 1 m/s into the actuator for a second of wall time.
  motionChannel = client.advertise({ topic: motionTopic, encoding: "json", schemaName: "MotionVW" });
  let n = 0;
  const iv = setInterval(() => {
    client.sendMessage(motionChannel, enc.encode(JSON.stringify({ v: 1.0, w: 0.0 })));
    if (++n === 10) {
      clearInterval(iv);
      setTimeout(() => finish(null), 500);
    }
  }, 100);
});
client.on("message", (m) => {
  const topic = subs.get(m.subscriptionId);
  const data = JSON.parse(dec.decode(m.data));
  if (topic === poseTopic) poses.push(data);
  if (topic === "/tf") out.tf = (out.tf || 0) + 1, out.tfFrames = data.transforms.map((t) => t.child_frame_id);
});
