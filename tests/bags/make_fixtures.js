// Bag fixtures for plumb's tests, written by the official writers: @mcap/core (MCAP),
// @foxglove/rosmsg2-serialization (ROS 2 CDR), @foxglove/rosmsg-serialization (ROS 1), and
// sql.js (SQLite) for rosbag2's .db3 (no npm package writes rosbag2 bags; the tables are
// rosbag2's own DDL for each schema generation).
//   node make_fixtures.js OUT_DIR examples/mems_protocol.csv
// The CSV's rows become sensor_msgs/Imu messages (accelerometer and gyroscope as they are,
// raw counts), stamped 1700000000 s + t exactly; sim.mcap holds a small physical-units
// recording with a magnetometer and a temperature topic.
const { McapWriter } = require("@mcap/core");
const { parse } = require("@foxglove/rosmsg");
const { MessageWriter: CdrWriter } = require("@foxglove/rosmsg2-serialization");
const { MessageWriter: Ros1Writer } = require("@foxglove/rosmsg-serialization");
const zstd = require("@foxglove/wasm-zstd"), lz4js = require("lz4js"), initSqlJs = require("sql.js");
const fs = require("fs"), path = require("path");

// `node make_fixtures.js --mcap IN.csv OUT.mcap`: only that CSV (t,ax,ay,az,gx,gy,gz) as a
// zstd MCAP, for bench/bag_read.sh.
const [out, csvPath, mcapOut] = process.argv.slice(2);
const SEP = "=".repeat(80) + "\nMSG: ";
const HEADER = (r1) => `${SEP}std_msgs/Header\n${r1 ? "uint32 seq\ntime stamp\nstring frame_id\n" : "builtin_interfaces/Time stamp\nstring frame_id\n" + SEP + "builtin_interfaces/Time\nint32 sec\nuint32 nanosec\n"}`;
const VEC3 = `${SEP}geometry_msgs/Vector3\nfloat64 x\nfloat64 y\nfloat64 z\n`;
const QUAT = (r1) => `${SEP}geometry_msgs/Quaternion\n${r1 ? "float64 x\nfloat64 y\nfloat64 z\nfloat64 w\n" : "float64 x 0\nfloat64 y 0\nfloat64 z 0\nfloat64 w 1\n"}`;
const DEFS = {
  Imu: (r1) => `std_msgs/Header header\ngeometry_msgs/Quaternion orientation\nfloat64[9] orientation_covariance\ngeometry_msgs/Vector3 angular_velocity\nfloat64[9] angular_velocity_covariance\ngeometry_msgs/Vector3 linear_acceleration\nfloat64[9] linear_acceleration_covariance\n${HEADER(r1)}${QUAT(r1)}${VEC3}`,
  MagneticField: (r1) => `std_msgs/Header header\ngeometry_msgs/Vector3 magnetic_field\nfloat64[9] magnetic_field_covariance\n${HEADER(r1)}${VEC3}`,
  Temperature: (r1) => `std_msgs/Header header\nfloat64 temperature\nfloat64 variance\n${HEADER(r1)}`,
};
const writers = {};
function writer(type, r1) {
  const k = type + r1;
  if (!writers[k]) writers[k] = r1 ? new Ros1Writer(parse(DEFS[type](r1))) : new CdrWriter(parse(DEFS[type](r1), { ros2: true }));
  return writers[k];
}
const T0 = 1700000000n * 1000000000n;
const secNs = (ns) => ({ sec: Number(ns / 1000000000n), nsec: Number(ns % 1000000000n), nanosec: Number(ns % 1000000000n) });
const z9 = new Float64Array(9);
function imuMsg(ns, a, w, seq) {
  return { header: { seq, stamp: secNs(ns), frame_id: "imu_link" }, orientation: { x: 0, y: 0, z: 0, w: 1 }, orientation_covariance: z9, angular_velocity: { x: w[0], y: w[1], z: w[2] }, angular_velocity_covariance: z9, linear_acceleration: { x: a[0], y: a[1], z: a[2] }, linear_acceleration_covariance: z9 };
}

// The CSV's samples, times as exact nanoseconds from the text.
function readCsv(p) {
  const lines = fs.readFileSync(p, "utf8").split(/\r?\n/).filter((l) => l.trim() !== "");
  return lines.slice(1).map((l) => {
    const f = l.split(",");
    const [i, frac = ""] = f[0].split(".");
    const ns = BigInt(i) * 1000000000n + BigInt((frac + "000000000").slice(0, 9));
    return { ns: T0 + ns, a: f.slice(1, 4).map(Number), w: f.slice(4, 7).map(Number) };
  });
}

async function writeMcap(file, items, { comp = "zstd", summary = true, r1 = false, chunks = true }) {
  const parts = []; let pos = 0n;
  const writable = { position: () => pos, write: async (b) => { parts.push(Buffer.from(b)); pos += BigInt(b.byteLength); } };
  const compressChunk = comp === "none" ? undefined : (d) => ({ compression: comp, compressedData: comp === "zstd" ? new Uint8Array(zstd.compress(d, 3)) : new Uint8Array(lz4js.compress(d)) });
  const s = summary;
  const w = new McapWriter({ writable, compressChunk, useChunks: chunks, chunkSize: 64 * 1024, useStatistics: s, useSummaryOffsets: s, useChunkIndex: s, useMessageIndex: s, repeatSchemas: s, repeatChannels: s, useAttachmentIndex: s, useMetadataIndex: s });
  await w.start({ profile: r1 ? "ros1" : "ros2", library: "plumb tests/bags/make_fixtures.js" });
  const channels = {};
  for (const it of items) {
    if (!(it.topic in channels)) {
      const schemaId = await w.registerSchema({ name: r1 ? `sensor_msgs/${it.type}` : `sensor_msgs/msg/${it.type}`, encoding: r1 ? "ros1msg" : "ros2msg", data: new TextEncoder().encode(DEFS[it.type](r1)) });
      channels[it.topic] = await w.registerChannel({ schemaId, topic: it.topic, messageEncoding: r1 ? "ros1" : "cdr", metadata: new Map() });
    }
    await w.addMessage({ channelId: channels[it.topic], sequence: it.seq, logTime: it.recv, publishTime: it.recv, data: writer(it.type, r1).writeMessage(it.msg) });
  }
  await w.end();
  fs.writeFileSync(file, Buffer.concat(parts));
}

const DDL = (ver) => {
  const topics = ["id INTEGER PRIMARY KEY", "name TEXT NOT NULL", "type TEXT NOT NULL", "serialization_format TEXT NOT NULL"];
  if (ver >= 2) topics.push("offered_qos_profiles TEXT NOT NULL");
  if (ver >= 4) topics.push("type_description_hash TEXT NOT NULL");
  const s = [`CREATE TABLE topics(${topics.join(",")});`, "CREATE TABLE messages(id INTEGER PRIMARY KEY,topic_id INTEGER NOT NULL,timestamp INTEGER NOT NULL, data BLOB NOT NULL);", "CREATE INDEX timestamp_idx ON messages (timestamp ASC);"];
  if (ver >= 3) s.push("CREATE TABLE schema(schema_version INTEGER PRIMARY KEY,ros_distro TEXT NOT NULL);", "CREATE TABLE metadata(id INTEGER PRIMARY KEY,metadata_version INTEGER NOT NULL,metadata TEXT NOT NULL);");
  if (ver >= 4) s.push("CREATE TABLE message_definitions(id INTEGER PRIMARY KEY,topic_type TEXT NOT NULL,encoding TEXT NOT NULL,encoded_message_definition TEXT NOT NULL,type_description_hash TEXT NOT NULL);");
  return s;
};

function metadataYaml(storage, file, n, t0, t1) {
  return `rosbag2_bagfile_information:\n  version: 5\n  storage_identifier: ${storage}\n  duration:\n    nanoseconds: ${t1 - t0}\n  starting_time:\n    nanoseconds_since_epoch: ${t0}\n  message_count: ${n}\n  topics_with_message_count:\n    - topic_metadata:\n        name: /imu/data_raw\n        type: sensor_msgs/msg/Imu\n        serialization_format: cdr\n        offered_qos_profiles: ""\n      message_count: ${n}\n  compression_format: ""\n  compression_mode: ""\n  relative_file_paths:\n    - ${file}\n  files:\n    - path: ${file}\n      starting_time:\n        nanoseconds_since_epoch: ${t0}\n      duration:\n        nanoseconds: ${t1 - t0}\n      message_count: ${n}\n`;
}

function writeDb3(SQL, file, ver, samples) {
  const db = new SQL.Database();
  for (const s of DDL(ver)) db.run(s);
  if (ver >= 3) db.run("INSERT INTO schema VALUES (?,?)", [ver, ver >= 4 ? "jazzy" : "humble"]);
  if (ver >= 4) db.run("INSERT INTO message_definitions (topic_type,encoding,encoded_message_definition,type_description_hash) VALUES (?,?,?,?)", ["sensor_msgs/msg/Imu", "ros2msg", DEFS.Imu(false), ""]);
  const vals = [1, "/imu/data_raw", "sensor_msgs/msg/Imu", "cdr"]; if (ver >= 2) vals.push(""); if (ver >= 4) vals.push("");
  db.run(`INSERT INTO topics VALUES (${vals.map(() => "?").join(",")})`, vals);
  db.run("BEGIN");
  const st = db.prepare("INSERT INTO messages (topic_id,timestamp,data) VALUES (?,?,?)");
  samples.forEach((s, i) => st.run([1, s.ns.toString(), writer("Imu", false).writeMessage(imuMsg(s.ns, s.a, s.w, i))]));
  st.free();
  db.run("COMMIT");
  fs.writeFileSync(file, Buffer.from(db.export()));
  db.close();
}

// 60 s at 100 Hz, physical units: gravity on z with a little noise-free motion, a
// magnetometer at 10 Hz in tesla, a temperature at 1 Hz, and a decoy Temperature topic.
function simItems({ zeroStamps = false } = {}) {
  const items = [];
  for (let i = 0; i < 6000; i++) {
    const ns = T0 + BigInt(i) * 10000000n, t = i / 100;
    const a = [0.1 * Math.sin(t), 0.2, 9.80665], w = [0.01, -0.02 * Math.cos(t), 0.03];
    const stamp = zeroStamps ? 0n : ns;
    items.push({ topic: "/imu/data", type: "Imu", seq: i, recv: ns + 2000000n, msg: imuMsg(stamp, a, w, i) });
    if (i % 10 === 0) items.push({ topic: "/imu/mag", type: "MagneticField", seq: i, recv: ns + 2000000n, msg: { header: { seq: i, stamp: secNs(stamp), frame_id: "imu_link" }, magnetic_field: { x: 2e-5, y: 1e-5 * Math.cos(t), z: -4e-5 }, magnetic_field_covariance: z9 } });
    if (i % 100 === 0) {
      items.push({ topic: "/imu/temperature", type: "Temperature", seq: i, recv: ns + 2000000n, msg: { header: { seq: i, stamp: secNs(stamp), frame_id: "" }, temperature: 25 + 0.1 * t, variance: 0 } });
      items.push({ topic: "/cpu/temperature", type: "Temperature", seq: i, recv: ns + 2000000n, msg: { header: { seq: i, stamp: secNs(stamp), frame_id: "" }, temperature: 50, variance: 0 } });
    }
  }
  return items;
}

async function csvToMcap() {
  const samples = readCsv(csvPath);
  const items = function* () {  // one message at a time: an hour at 400 Hz is 1.4 M of them
    for (let i = 0; i < samples.length; i++) yield { topic: "/imu/data_raw", type: "Imu", seq: i, recv: samples[i].ns + 1000000n, msg: imuMsg(samples[i].ns, samples[i].a, samples[i].w, i) };
  };
  await writeMcap(mcapOut, items(), { comp: "zstd" });
  console.log(`wrote ${mcapOut} (${samples.length} messages)`);
}

(async () => {
  await zstd.isLoaded;
  if (out === "--mcap") return csvToMcap();
  fs.mkdirSync(out, { recursive: true });
  const samples = readCsv(csvPath);
  const items = samples.map((s, i) => ({ topic: "/imu/data_raw", type: "Imu", seq: i, recv: s.ns + 1000000n, msg: imuMsg(s.ns, s.a, s.w, i) }));
  const o = (f) => path.join(out, f);
  for (const comp of ["zstd", "lz4", "none"]) await writeMcap(o(`example_cdr_${comp}.mcap`), items, { comp });
  await writeMcap(o("example_ros1_zstd.mcap"), items, { comp: "zstd", r1: true });
  await writeMcap(o("example_ros1_lz4.mcap"), items, { comp: "lz4", r1: true });
  await writeMcap(o("example_cdr_zstd_nosummary.mcap"), items, { comp: "zstd", summary: false });
  await writeMcap(o("example_cdr_unchunked.mcap"), items, { chunks: false });
  // A recording cut short by a crash: the first 60 % of the bytes.
  const whole = fs.readFileSync(o("example_cdr_zstd_nosummary.mcap"));
  fs.writeFileSync(o("truncated.mcap"), whole.subarray(0, Math.floor(whole.length * 0.6)));
  await writeMcap(o("sim.mcap"), simItems(), { comp: "zstd" });
  await writeMcap(o("sim_zero_stamps.mcap"), simItems({ zeroStamps: true }), { comp: "lz4" });

  const SQL = await initSqlJs();
  const n = samples.length, t0 = samples[0].ns, t1 = samples[n - 1].ns;
  for (const ver of [1, 2, 3, 4]) {
    const dir = o(`rosbag2_schema${ver}`);
    fs.mkdirSync(dir, { recursive: true });
    writeDb3(SQL, path.join(dir, `rosbag2_schema${ver}_0.db3`), ver, samples);
    fs.writeFileSync(path.join(dir, "metadata.yaml"), metadataYaml("sqlite3", `rosbag2_schema${ver}_0.db3`, n, t0, t1));
  }
  fs.copyFileSync(path.join(o("rosbag2_schema4"), "rosbag2_schema4_0.db3"), o("bare.db3"));
  fs.mkdirSync(o("rosbag2_crashed"), { recursive: true });  // no metadata.yaml
  fs.copyFileSync(path.join(o("rosbag2_schema3"), "rosbag2_schema3_0.db3"), path.join(o("rosbag2_crashed"), "rec_0.db3"));
  fs.mkdirSync(o("rosbag2_mcap"), { recursive: true });
  fs.copyFileSync(o("example_cdr_zstd.mcap"), path.join(o("rosbag2_mcap"), "rosbag2_mcap_0.mcap"));
  fs.writeFileSync(path.join(o("rosbag2_mcap"), "metadata.yaml"), metadataYaml("mcap", "rosbag2_mcap_0.mcap", n, t0, t1));
  console.log(`make_fixtures.js: wrote the MCAP and rosbag2 fixtures in ${out}`);
})().catch((e) => { console.error(e); process.exit(1); });
