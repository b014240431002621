// An independent client of mcakit's live server: Foxglove's own @foxglove/ws-protocol
// FoxgloveClient over the `ws` package, against a running grasp part (live.allow_writes on).
//   node check_live.mjs ws://127.0.0.1:PORT
// Checks serverInfo, the advertised schemas, a vector, an image and the time messages
// (increasing timestamps, sane values), reads every parameter, sets a runtime one and sees
// the part's behaviour change, and sees a static one refused. Every advertised foxglove.*
// schema must equal the one @foxglove/schemas publishes (pinned in package-lock.json), and
// every message received is validated (ajv) against its channel's schema. Prints what it
// checked; exit 0 when everything holds, 1 otherwise; gives up after 60 s.
import wsProtocol from "@foxglove/ws-protocol";
import Ajv from "ajv";
import { createRequire } from "module";
import { isDeepStrictEqual } from "util";
import WebSocket from "ws";

const published = createRequire(import.meta.url)("@foxglove/schemas/jsonschema");

const { FoxgloveClient } = wsProtocol;

const url = process.argv[2];
if (!url) {
  console.error("usage: node check_live.mjs ws://HOST:PORT");
  process.exit(2);
}
const problems = [];
const check = (ok, what) => { if (!ok) problems.push(what); };
const giveUp = setTimeout(() => { console.error("node live client: timed out; so far: " + problems.join("; ")); process.exit(1); }, 60000);

const ws = new WebSocket(url, [FoxgloveClient.SUPPORTED_SUBPROTOCOL]);
const client = new FoxgloveClient({ ws });
const decoder = new TextDecoder();

// Events as promises: the next one that `pred` accepts.
function next(event, pred = () => true, ms = 20000) {
  return new Promise((resolve, reject) => {
    const t = setTimeout(() => { client.off(event, on); reject(new Error("no " + event + " within " + ms + " ms")); }, ms);
    const on = (e) => { if (pred(e)) { clearTimeout(t); client.off(event, on); resolve(e); } };
    client.on(event, on);
  });
}
// Where two JSON values first differ, as a path (for the report).
function firstDifference(a, b, path = "") {
  if (typeof a !== "object" || typeof b !== "object" || a === null || b === null) return isDeepStrictEqual(a, b) ? null : path || "/";
  for (const k of new Set([...Object.keys(a), ...Object.keys(b)])) {
    if (!(k in a)) return path + "/" + k + " (missing)";
    if (!(k in b)) return path + "/" + k + " (not published)";
    const d = firstDifference(a[k], b[k], path + "/" + k);
    if (d) return d;
  }
  return null;
}
// Every message of every subscription, validated against its channel's schema.
const ajv = new Ajv({ strict: false, allErrors: true });
const validators = new Map();  // channel id -> {topic, validate, seen}
const channelOfSub = new Map();
const subscribe = (channelId) => {
  const sub = client.subscribe(channelId);
  channelOfSub.set(sub, channelId);
  return sub;
};
client.on("message", (m) => {
  const v = validators.get(channelOfSub.get(m.subscriptionId));
  if (!v) return;
  let msg = null;
  try { msg = JSON.parse(decoder.decode(m.data)); } catch { problems.push(v.topic + ": a message is not JSON"); return; }
  ++v.seen;
  if (!v.validate(msg)) problems.push(v.topic + ": a message does not follow its schema: " + ajv.errorsText(v.validate.errors).slice(0, 300));
});
const statuses = [];
client.on("status", (s) => statuses.push(s));
client.on("error", (e) => problems.push("client error: " + (e && e.message)));

try {
  const infoP = next("serverInfo");
  const advP = next("advertise");
  const info = await infoP;
  check(ws.protocol === "foxglove.websocket.v1", "subprotocol echoed: " + ws.protocol);
  check(info.name === "grasp", "serverInfo.name " + info.name);
  for (const cap of ["parameters", "parametersSubscribe", "time", "clientPublish"])
    check(info.capabilities.includes(cap), "capability " + cap + " in " + JSON.stringify(info.capabilities));
  check(JSON.stringify(info.supportedEncodings) === '["json"]', "supportedEncodings " + JSON.stringify(info.supportedEncodings));
  const channels = await advP;
  const byTopic = new Map(channels.map((c) => [c.topic, c]));
  const ctl = byTopic.get("/hand/controller/so");
  const pad = byTopic.get("/hand/features0/so");
  const img = byTopic.get("/blackboards/left_image");
  check(ctl && ctl.encoding === "json" && ctl.schemaEncoding === "jsonschema", "vector channel /hand/controller/so");
  if (ctl) {
    const schema = JSON.parse(ctl.schema);
    check(schema.type === "object" && schema.properties.grasp_error && schema.properties.grasp_error.type === "number",
          "schema of /hand/controller/so has grasp_error");
  }
  check(img && img.schemaName === "foxglove.CompressedImage", "image channel foxglove.CompressedImage");
  if (img) {
    const schema = JSON.parse(img.schema);
    for (const f of ["timestamp", "frame_id", "data", "format"]) check(schema.properties[f], "CompressedImage schema field " + f);
  }
  for (const c of channels) {
    let schema = null;
    try { schema = JSON.parse(c.schema); } catch { /* said below */ }
    check(schema !== null, "schema of " + c.topic + " is JSON");
    if (schema === null) continue;
    if (c.schemaName.startsWith("foxglove.")) {
      const pub = published[c.schemaName.slice("foxglove.".length)];
      check(pub, c.topic + ": " + c.schemaName + " is one of @foxglove/schemas");
      if (pub && !isDeepStrictEqual(schema, pub)) problems.push(c.topic + ": the advertised " + c.schemaName + " differs from @foxglove/schemas' at " + firstDifference(schema, pub));
      if (pub) schema = pub;
    }
    try {
      validators.set(c.id, { topic: c.topic, validate: ajv.compile(schema), seen: 0 });
    } catch (e) {
      problems.push("schema of " + c.topic + " is not a JSON schema ajv compiles: " + e.message);
    }
  }

  // time messages: increasing
  const times = [];
  const timeOn = (t) => times.push(t.timestamp);
  client.on("time", timeOn);

  // a vector: increasing timestamps, sane values
  const ctlSub = subscribe(ctl.id);
  const padSub = subscribe(pad.id);
  const ctlMsgs = [];
  const padValues = [];
  client.on("message", (m) => {
    if (m.subscriptionId === ctlSub) ctlMsgs.push([m.timestamp, JSON.parse(decoder.decode(m.data))]);
    if (m.subscriptionId === padSub) padValues.push(JSON.parse(decoder.decode(m.data)));
  });
  const imgSub = subscribe(img.id);
  const image = await next("message", (m) => m.subscriptionId === imgSub);
  const imgJson = JSON.parse(decoder.decode(image.data));
  check(imgJson.format === "png" || imgJson.format === "jpeg", "image format " + imgJson.format);
  const bytes = Buffer.from(imgJson.data, "base64");
  check(bytes.length > 1000 && bytes.subarray(1, 4).toString() === "PNG", "image data is a PNG of " + bytes.length + " bytes");
  check(Number.isInteger(imgJson.timestamp.sec) && Number.isInteger(imgJson.timestamp.nsec), "image timestamp {sec, nsec}");
  // the image's own stamp is the instant of its log time, on the same (wall) clock, as
  // Foxglove's panels and ROS header stamps expect (the offset between the clocks is read once
  // per server, so allow a microsecond of rounding)
  const inner = BigInt(imgJson.timestamp.sec) * 1000000000n + BigInt(imgJson.timestamp.nsec);
  const skew = Number(inner - BigInt(image.timestamp));
  check(Math.abs(skew) <= 1000, "image timestamp equals its log time (off by " + skew + " ns)");
  client.unsubscribe(imgSub);

  // the vision overlay on the left image, and the statistics
  const plan = byTopic.get("/blackboards/plan");
  const stats = byTopic.get("/mcakit/stats");
  check(plan && plan.schemaName === "foxglove.ImageAnnotations", "plan channel foxglove.ImageAnnotations");
  check(stats && stats.schemaName === "mcakit.Stats", "statistics channel /mcakit/stats");
  if (plan && stats) {
    const planSub = subscribe(plan.id);
    const statsSub = subscribe(stats.id);
    const ann = JSON.parse(decoder.decode((await next("message", (m) => m.subscriptionId === planSub)).data));
    check(Array.isArray(ann.circles) && Array.isArray(ann.points) && Array.isArray(ann.texts), "annotations: circles, points, texts");
    check(ann.circles.length === 2 && ann.circles.every((c) => c.position.x > 0 && c.position.y > 0), "two grasp points on the image: " + JSON.stringify(ann.circles.map((c) => c.position)));
    check(ann.points.some((p) => p.type === 3 && p.points.length > 3), "a grasp region as a line strip");
    // once a second, the first taken at the loops' first cycle (then 0 cycles, which a client
    // subscribing early receives): within 5 s one shows the loops running
    const statsOf = (m) => JSON.parse(decoder.decode(m.data));
    let lastStats = null;
    const running = await next("message", (m) => {
      if (m.subscriptionId !== statsSub) return false;
      lastStats = statsOf(m);
      return lastStats.loops.hand.cycles > 100 && lastStats.loops.vision.cycles > 10;
    }, 5000).catch(() => null);
    const st = running ? statsOf(running) : lastStats;
    check(running !== null, "statistics: cycles " + JSON.stringify(lastStats && lastStats.loops));
    check(st && st.modules["hand.controller"] && st.modules["hand.controller"].faults === 0, "statistics: module hand.controller");
    client.unsubscribe(planSub);
    client.unsubscribe(statsSub);
  }

  // the 3-D grasp points and the head's frame
  const scene = byTopic.get("/blackboards/plan/scene");
  const head = byTopic.get("/blackboards/frames");
  check(scene && scene.schemaName === "foxglove.SceneUpdate" && JSON.parse(scene.schema).title === "foxglove.SceneUpdate", "scene channel foxglove.SceneUpdate with its schema");
  check(head && head.schemaName === "foxglove.FrameTransform" && JSON.parse(head.schema).required.includes("child_frame_id"), "frame channel foxglove.FrameTransform with its schema");
  if (scene && head) {
    const sceneSub = subscribe(scene.id);
    const headSub = subscribe(head.id);
    const su = JSON.parse(decoder.decode((await next("message", (m) => m.subscriptionId === sceneSub)).data));
    check(Array.isArray(su.deletions) && su.entities.length === 1 && su.entities[0].frame_id === "HCS", "scene: one entity in HCS");
    check(su.entities[0].spheres.length === 2 && su.entities[0].spheres.every((s) => s.pose.position.z > 0.1), "scene: two grasp points in front of the head: " + JSON.stringify(su.entities[0].spheres.map((s) => s.pose.position)));
    const tf = JSON.parse(decoder.decode((await next("message", (m) => m.subscriptionId === headSub)).data));
    const q = tf.rotation;
    check(tf.parent_frame_id === "WCS" && tf.child_frame_id === "HCS", "frame transform WCS -> HCS: " + tf.parent_frame_id + " -> " + tf.child_frame_id);
    check(Math.abs(Math.hypot(q.x, q.y, q.z, q.w) - 1) < 1e-9 && tf.translation.z > 0.1, "frame transform: unit rotation, head above the table: " + JSON.stringify(tf));
    client.unsubscribe(sceneSub);
    client.unsubscribe(headSub);
  }

  await new Promise((r) => setTimeout(r, 1000));
  for (const t of ["/hand/controller/so", "/blackboards/left_image", "/blackboards/plan", "/blackboards/plan/scene", "/blackboards/frames", "/mcakit/stats"])
    check([...validators.values()].some((v) => v.topic === t && v.seen > 0), "messages of " + t + " validated against its schema");
  check(ctlMsgs.length >= 10, "controller messages: " + ctlMsgs.length);
  if (ctlMsgs.length >= 2) {
    // By their own timestamps: at most one per period of rate_hz (30) and its 2 % tolerance in
    // the long run, plus what the gate's half period of slack lets through at the window's two
    // edges (one message each).
    const span = Number(ctlMsgs[ctlMsgs.length - 1][0] - ctlMsgs[0][0]) / 1e9;
    const rate = (ctlMsgs.length - 1) / span;
    check(rate > 10 && rate <= 30 * 1.02 + 2 / span, "controller messages per second: " + rate.toFixed(1) + " over " + span.toFixed(2) + " s");
  }
  for (let i = 1; i < ctlMsgs.length; ++i) check(ctlMsgs[i][0] > ctlMsgs[i - 1][0], "controller timestamps increase at " + i);
  for (const [, v] of ctlMsgs)
    check(typeof v.state === "number" && (v.grasp_error === null || Number.isFinite(v.grasp_error)), "controller values: " + JSON.stringify(v));
  check(times.length >= 5, "time messages: " + times.length);
  for (let i = 1; i < times.length; ++i) check(times[i] >= times[i - 1], "time advances at " + i);
  const nowNs = BigInt(Date.now()) * 1000000n;
  if (ctlMsgs.length) {
    const dt = Number(nowNs - ctlMsgs[ctlMsgs.length - 1][0]) / 1e9;
    check(Math.abs(dt) < 5, "message timestamps are wall-clock time (off by " + dt + " s)");
  }

  // every parameter
  client.getParameters([], "all");
  const all = await next("parameterValues", (p) => p.id === "all");
  const params = new Map(all.parameters.map((p) => [p.name, p]));
  check(params.size > 50, "parameters: " + params.size);
  const thr = params.get("hand.features0.threshold_counts");
  check(thr && thr.value === 50 && thr.type === "float64", "hand.features0.threshold_counts = 50 (float64): " + JSON.stringify(thr));
  check(params.get("hand.gripper.object_present")?.value === true, "a boolean parameter");

  // behaviour: once the finger touches, a contact threshold above any count ends the contact
  await next("message", (m) => m.subscriptionId === padSub && JSON.parse(decoder.decode(m.data)).contact === 1, 30000);
  client.subscribeParameterUpdates(["hand.features0.threshold_counts"]);
  const updateP = next("parameterValues", (p) => p.id === undefined && p.parameters.some((x) => x.name === "hand.features0.threshold_counts"));
  client.setParameters([{ name: "hand.features0.threshold_counts", value: 4095 }], "set1");
  const answer = await next("parameterValues", (p) => p.id === "set1");
  check(answer.parameters.length === 1 && answer.parameters[0].value === 4095, "setParameters answer: " + JSON.stringify(answer));
  const update = await updateP;
  check(update.parameters[0].value === 4095, "parameter update broadcast: " + JSON.stringify(update));
  await next("message", (m) => m.subscriptionId === padSub && JSON.parse(decoder.decode(m.data)).contact === 0, 10000);
  console.log("node live client: contact ended after threshold_counts = 4095");

  // a static one: refused, unchanged
  const before = statuses.length;
  client.setParameters([{ name: "hand.gripper.max_opening_mm", value: 80 }], "set2");
  await next("parameterValues", (p) => p.id === "set2");
  const refusal = statuses.slice(before).find((s) => s.level === 2 && /static/.test(s.message));
  check(refusal, "static parameter refused with a status error: " + JSON.stringify(statuses.slice(before)));
  client.getParameters(["hand.gripper.max_opening_mm"], "get2");
  const after = await next("parameterValues", (p) => p.id === "get2");
  check(after.parameters[0].value === 110, "static parameter unchanged: " + JSON.stringify(after.parameters));
  client.off("time", timeOn);
} catch (e) {
  problems.push(String(e && e.message ? e.message : e));
}
clearTimeout(giveUp);
client.close();
if (problems.length) {
  console.error("node live client: FAILED:\n  " + problems.join("\n  "));
  process.exit(1);
}
console.log("node live client: OK: serverInfo, advertise, vector, image, annotations, scene, frame transform, statistics, time, parameters (set, refused)");
process.exit(0);
