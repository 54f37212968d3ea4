// The OFFICIAL BSI Flex 335 v2.0 SapientMessage type (not ours), loaded with
// protobufjs from web/node_modules for the C2 tests' decoders
// (decode_sapient.cjs, sapient_peer.cjs): the standard's .proto files in
// SAPIENT_PROTO_DIR (../shared/reference/c2/sapient), the google/protobuf
// ones from protobufjs's own copy.
//   const { protobuf, SapientMessage } = require('./sapient_proto.cjs')(webDir, protoDir);
const path = require('path'), fs = require('fs');
module.exports = (webDir, dir) => {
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
  return { protobuf, root, SapientMessage: root.lookupType('sapient_msg.bsi_flex_335_v2_0.SapientMessage') };
};
