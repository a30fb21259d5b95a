// Reads an MCAP with the official @mcap/core stream reader and decodes its sensor_msgs/Imu
// messages with the official deserialisers (CDR or ROS 1, by the channel's encoding):
//   node read_mcap.js FILE.mcap
// prints one line per Imu message: topic, stamp sec, nanosec, log time, ax ay az gx gy gz.
const { McapStreamReader } = require("@mcap/core");
const { parse } = require("@foxglove/rosmsg");
const { MessageReader: CdrReader } = require("@foxglove/rosmsg2-serialization");
const { MessageReader: Ros1Reader } = require("@foxglove/rosmsg-serialization");
const fs = require("fs");
const reader = new McapStreamReader();
reader.append(fs.readFileSync(process.argv[2]));
const schemas = new Map(), channels = new Map(), lines = [];
let rec, sawFooter = false;
while ((rec = reader.nextRecord())) {
  if (rec.type === "Schema") schemas.set(rec.id, rec);
  else if (rec.type === "Channel") {
    const s = schemas.get(rec.schemaId), r1 = rec.messageEncoding === "ros1";
    const defs = parse(new TextDecoder().decode(s.data), { ros2: !r1 });
    channels.set(rec.id, { topic: rec.topic, type: s.name, reader: r1 ? new Ros1Reader(defs) : new CdrReader(defs) });
  } else if (rec.type === "Message") {
    const c = channels.get(rec.channelId);
    if (!c.type.endsWith("Imu")) continue;
    const m = c.reader.readMessage(rec.data), st = m.header.stamp;
    const a = m.linear_acceleration, w = m.angular_velocity;
    lines.push([c.topic, st.sec, st.nanosec ?? st.nsec, rec.logTime, a.x, a.y, a.z, w.x, w.y, w.z].join(" "));
  } else if (rec.type === "Footer") sawFooter = true;
}
if (!reader.done() || !sawFooter) { console.error("read_mcap.js: the file does not end with a footer"); process.exit(1); }
console.log(lines.join("\n"));
