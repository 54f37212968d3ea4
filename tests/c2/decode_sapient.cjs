// Decodes `skywatch export sapient` output with protobufjs and the official
// BSI Flex 335 v2.0 .proto files (../shared/reference/c2/sapient), not ours:
// splits the 4-byte little-endian length prefixes, verifies and decodes every
// SapientMessage, prints one JSON line each; exit 1 on any error.
//   node decode_sapient.cjs WEB_DIR SAPIENT_PROTO_DIR FILE
const path = require('path'), fs = require('fs');
const [webDir, dir, file] = process.argv.slice(2);
const protobuf = require(path.join(webDir, 'node_modules/protobufjs'));
const root = new protobuf.Root();
root.resolvePath = (origin, target) => {
  if (target.startsWith('sapient_msg/')) return path.join(dir, target.slice('sapient_msg/'.length));
  if (target.startsWith('google/protobuf/')) {
    const shipped = path.join(webDir, 'node_modules/protobufjs', target);
    return fs.existsSync(shipped) ? shipped : target;
  }
  return target;
};
root.loadSync('sapient_msg/bsi_flex_335_v2_0/sapient_message.proto', { keepCase: true });
const SapientMessage = root.lookupType('sapient_msg.bsi_flex_335_v2_0.SapientMessage');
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
