// The sensor topics of a PX4 ULog as text, decoded by @foxglove/ulog (an independent reader):
//   node dump_ulog.js FILE.ulg
// prints one line per message of sensor_accel, sensor_gyro, sensor_mag, sensor_combined and
// vehicle_imu: topic, multi_id, then every numeric field as `name=value` in the order the
// format defines them (arrays as name[i]); floats printed with 9 significant digits
// (float32 round-trips), integers exactly.
const path = require("path");
const { ULog, MessageType } = require(path.join(__dirname, "../bags/node_modules/@foxglove/ulog"));
const { FileReader } = require(path.join(__dirname, "../bags/node_modules/@foxglove/ulog/node"));

const TOPICS = new Set(["sensor_accel", "sensor_gyro", "sensor_mag", "sensor_combined", "vehicle_imu"]);

function fmtNum(v, type) {
  if (typeof v === "bigint") return v.toString();
  if (typeof v === "boolean") return v ? "1" : "0";
  if (type === "float") return Number.isFinite(v) ? Number(Math.fround(v)).toPrecision(9) : String(v);
  if (type === "double") return Number.isFinite(v) ? v.toPrecision(17) : String(v);
  return String(v);
}

async function main() {
  const ulog = new ULog(new FileReader(process.argv[2]));
  await ulog.open();
  const defs = ulog.header.definitions;
  const subs = ulog.subscriptions;
  const want = new Set();
  for (const [id, s] of subs) if (TOPICS.has(s.name)) want.add(id);
  const out = [];
  // readMessages orders by timestamp across topics; each topic's own order is kept.
  for await (const msg of ulog.readMessages({ msgIds: want, includeLogs: false })) {
    if (msg.type !== MessageType.Data) continue;
    const s = subs.get(msg.msgId);
    const parts = [s.name, String(s.multiId)];
    for (const f of defs.get(s.name).fields) {
      if (f.name.startsWith("_padding")) continue;
      const v = msg.value[f.name];
      if (f.isComplex) continue;
      if (Array.isArray(v)) v.forEach((x, i) => parts.push(`${f.name}[${i}]=${fmtNum(x, f.type)}`));
      else parts.push(`${f.name}=${fmtNum(v, f.type)}`);
    }
    out.push(parts.join(" "));
  }
  process.stdout.write(out.join("\n") + (out.length ? "\n" : ""));
}
main().catch((e) => { console.error(`dump_ulog.js: ${process.argv[2]}: ${e.message}`); process.exit(1); });
