// Decodes `skywatch export sapient` output with protobufjs and the official
// BSI Flex 335 v2.0 .proto files (../shared/reference/c2/sapient), not ours:
// splits the 4-byte little-endian length prefixes, verifies and decodes every
// SapientMessage, prints one JSON line each; exit 1 on any error.
//   node decode_sapient.cjs WEB_DIR SAPIENT_PROTO_DIR FILE
const fs = require('fs');
const [webDir, dir, file] = process.argv.slice(2);
const { SapientMessage } = require('./sapient_proto.cjs')(webDir, dir);
const buf = fs.readFileSync(file);
let n = 0;
for (let off = 0; off < buf.length; ) {
  if (off + 4 > buf.length) { console.error(`truncated length prefix at ${off}`); process.exit(1); }
  const len = buf.readUInt32LE(off);
  if (off + 4 + len > buf.length) { console.error(`truncated message at ${off}`); process.exit(1); }
  const m = SapientMessage.decode(buf.subarray(off + 4, off + 4 + len));
  const err = SapientMessage.verify(m);
  if (err) { console.error(`message ${n}: ${err}`); process.exit(1); }
  console.log(JSON.stringify(SapientMessage.toObject(m, { enums: String, longs: String, oneofs: true })));
  off += 4 + len;
  ++n;
}
