// An independent MAVLink 2 peer for the interop test (mavlink_interop_test.cc),
// built on npm node-mavlink (its own generated message classes and CRC_EXTRA
// table). Sub-commands, results as JSON lines on stdout:
//   decode FILE             decode the frames in FILE (raw bytes)
//   encode                  print node-mavlink frames (hex) of a HEARTBEAT and a COMMAND_ACK
//   listen SKYWATCH ARGS..  bind UDP 127.0.0.1:0, run SKYWATCH ARGS with every "{PORT}"
//                           replaced by the port, decode every datagram until it exits
import { readFileSync } from 'node:fs';
import { spawn } from 'node:child_process';
import dgram from 'node:dgram';
import { PassThrough } from 'node:stream';
import {
  MavLinkPacketSplitter, MavLinkPacketParser, MavLinkProtocolV2, minimal, common,
} from 'node-mavlink';

const REGISTRY = { ...minimal.REGISTRY, ...common.REGISTRY };

const plain = (v) =>
  typeof v === 'bigint' ? v.toString() : Array.isArray(v) ? v.map(plain) : v;

// Decodes a byte stream; resolves to {packets, summary} once `input` ends.
function decodeStream(input) {
  return new Promise((resolve) => {
    const packets = [];
    let crcErrors = 0;
    const splitter = new MavLinkPacketSplitter({}, { onCrcError: () => ++crcErrors });
    const reader = input.pipe(splitter).pipe(new MavLinkPacketParser());
    reader.on('data', (packet) => {
      const clazz = REGISTRY[packet.header.msgid];
      const out = {
        msgid: packet.header.msgid, seq: packet.header.seq, sysid: packet.header.sysid,
        compid: packet.header.compid, magic: packet.header.magic,
        payload_length: packet.header.payloadLength, name: clazz ? clazz.MSG_NAME : null, fields: null,
      };
      if (clazz) {
        const data = packet.protocol.data(packet.payload, clazz);
        out.fields = {};
        for (const f of clazz.FIELDS) out.fields[f.name] = plain(data[f.name]);
      }
      packets.push(out);
    });
    reader.on('end', () =>
      resolve({
        packets,
        summary: {
          valid: splitter.validPackages, invalid: splitter.invalidPackages,
          unknown: splitter.unknownPackagesCount ?? 0, crc_errors: crcErrors,
        },
      }));
  });
}

function print({ packets, summary }) {
  for (const p of packets) process.stdout.write(JSON.stringify(p) + '\n');
  process.stdout.write(JSON.stringify({ summary }) + '\n');
}

async function decodeFile(path) {
  const input = new PassThrough();
  const done = decodeStream(input);
  input.end(readFileSync(path));
  print(await done);
}

function encode() {
  const v2 = new MavLinkProtocolV2(1, 1);  // the vehicle: system 1, autopilot component
  const hb = new minimal.Heartbeat();
  hb.type = minimal.MavType.QUADROTOR;
  hb.autopilot = minimal.MavAutopilot.PX4;
  hb.baseMode = 0x81 | 0x08;  // armed | custom mode | guided
  hb.customMode = 6 << 16;  // PX4: main mode 6 (offboard) in bits 16-23
  hb.systemStatus = minimal.MavState.ACTIVE;
  hb.mavlinkVersion = 3;
  const ack = new common.CommandAck();
  ack.command = common.MavCmd.NAV_LAND;
  ack.result = common.MavResult.ACCEPTED;
  ack.progress = 100;
  ack.resultParam2 = -123456;
  ack.targetSystem = 255;
  ack.targetComponent = 190;
  process.stdout.write(JSON.stringify({ name: 'HEARTBEAT', hex: v2.serialize(hb, 17).toString('hex') }) + '\n');
  process.stdout.write(JSON.stringify({ name: 'COMMAND_ACK', hex: v2.serialize(ack, 18).toString('hex') }) + '\n');
}

async function listen(binary, args) {
  const socket = dgram.createSocket('udp4');
  const input = new PassThrough();
  const done = decodeStream(input);
  let datagrams = 0;
  socket.on('message', (msg) => { ++datagrams; input.write(msg); });
  await new Promise((r) => socket.bind(0, '127.0.0.1', r));
  const port = socket.address().port;
  const child = spawn(binary, args.map((a) => a.replaceAll('{PORT}', String(port))),
    { stdio: ['ignore', 'ignore', 'inherit'] });
  const code = await new Promise((r) => child.on('exit', (c) => r(c)));
  await new Promise((r) => setTimeout(r, 300));  // drain what is still in flight on loopback
  socket.close();
  input.end();
  const result = await done;
  result.summary.datagrams = datagrams;
  result.summary.exit_code = code;
  print(result);
}

const [cmd, ...rest] = process.argv.slice(2);
if (cmd === 'decode') await decodeFile(rest[0]);
else if (cmd === 'encode') encode();
else if (cmd === 'listen') await listen(rest[0], rest.slice(1));
else {
  process.stderr.write('usage: peer.mjs decode FILE | encode | listen SKYWATCH ARGS...\n');
  process.exit(2);
}
