// A stand-in SAPIENT fusion node for the live test (docs/c2.md "Live
// SAPIENT"), written with protobufjs and the OFFICIAL BSI Flex 335 v2.0
// .proto files (../shared/reference/c2/sapient), not ours. Listens on
// 127.0.0.1:PORT (0: any; prints {"listening": port}), splits each
// connection's stream on the 4-byte little-endian length prefixes, decodes
// and verifies every SapientMessage and prints one JSON line per message:
//   {"conn": n, "recv_ms": ..., "msg": {...}}     (64-bit ints as strings)
//   {"conn": n, "error": "..."}                   (a broken message or order)
// It answers a Registration with a RegistrationAck and, after the second
// StatusReport of a connection, sends three Tasks: a request "Status" (the
// node should accept it), a request "Reset" and a look_at (it should
// reject both with a reason).
//   node sapient_peer.cjs WEB_DIR SAPIENT_PROTO_DIR PORT
const net = require('net');
const [webDir, dir, port] = process.argv.slice(2);
const { SapientMessage } = require('./sapient_proto.cjs')(webDir, dir);
const PEER_ID = '6b1f3c2d-4e5a-4b7c-8d9e-0f1a2b3c4d5e';
const print = (o) => process.stdout.write(JSON.stringify(o) + '\n');

function frame(content, nodeId) {
  const now = Date.now();
  const m = SapientMessage.fromObject({
    timestamp: { seconds: Math.floor(now / 1000), nanos: (now % 1000) * 1e6 },
    node_id: PEER_ID, destination_id: nodeId, ...content,
  });
  const err = SapientMessage.verify(m);
  if (err) throw new Error(err);
  const body = SapientMessage.encode(m).finish();
  const head = Buffer.alloc(4);
  head.writeUInt32LE(body.length, 0);
  return Buffer.concat([head, Buffer.from(body)]);
}

const TASKS = [
  { task_id: '01JFZ0000000000000000000S1', control: 'CONTROL_START', command: { request: 'Status' } },
  { task_id: '01JFZ0000000000000000000R2', control: 'CONTROL_START', command: { request: 'Reset' } },
  { task_id: '01JFZ0000000000000000000L3', control: 'CONTROL_START',
    command: { look_at: { range_bearing: { azimuth: 90, elevation: 10, range: 500,
      coordinate_system: 'RANGE_BEARING_COORDINATE_SYSTEM_DEGREES_M',
      datum: 'RANGE_BEARING_DATUM_TRUE' } } } },
];

let connections = 0;
const server = net.createServer((socket) => {
  const conn = ++connections;
  let buf = Buffer.alloc(0), n = 0, statuses = 0, nodeId = null;
  socket.on('data', (chunk) => {
    buf = Buffer.concat([buf, chunk]);
    while (buf.length >= 4) {
      const len = buf.readUInt32LE(0);
      if (buf.length < 4 + len) break;
      const body = buf.subarray(4, 4 + len);
      buf = buf.subarray(4 + len);
      let m;
      try {
        m = SapientMessage.decode(body);
      } catch (e) {
        print({ conn, error: `message ${n}: ${e.message}` });
        continue;
      }
      const err = SapientMessage.verify(m);
      if (err) print({ conn, error: `message ${n}: ${err}` });
      const o = SapientMessage.toObject(m, { enums: String, longs: String, oneofs: true });
      if (n === 0 && o.content !== 'registration') print({ conn, error: `first message is ${o.content}` });
      if (nodeId && o.node_id !== nodeId) print({ conn, error: `node_id changed to ${o.node_id}` });
      nodeId = nodeId || o.node_id;
      ++n;
      print({ conn, recv_ms: Date.now(), msg: o });
      if (o.content === 'registration') {
        socket.write(frame({ registration_ack: { acceptance: true } }, nodeId));
      } else if (o.content === 'status_report' && ++statuses === 2) {
        for (const task of TASKS) socket.write(frame({ task }, nodeId));
      }
    }
  });
  socket.on('error', () => {});
});
server.listen(Number(port), '127.0.0.1', () => print({ listening: server.address().port }));
