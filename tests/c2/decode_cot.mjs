// Decodes `skywatch export cot` output with @tak-ps/node-cot (an independent
// CoT implementation; its from_xml runs a JSON-schema check): one JSON line
// per event, or exit 1 naming the first line it rejects.
//   node decode_cot.mjs WEB_DIR FILE        (WEB_DIR: where node_modules is)
import fs from 'node:fs';
import path from 'node:path';
import { pathToFileURL } from 'node:url';

const [webDir, file] = process.argv.slice(2);
const { CoTParser } = await import(
  pathToFileURL(path.join(webDir, 'node_modules/@tak-ps/node-cot/dist/index.js')).href);
const lines = fs.readFileSync(file, 'utf8').split('\n');
if (lines.pop() !== '') { console.error('last event not ended by a newline'); process.exit(1); }
lines.forEach((line, i) => {
  let cot;
  try {
    cot = CoTParser.from_xml(line);
  } catch (e) {
    console.error(`line ${i + 1}: ${e.message}`);
    process.exit(1);
  }
  const a = cot.raw.event._attributes, p = cot.raw.event.point._attributes;
  const t = cot.raw.event.detail?.track?._attributes ?? {};
  console.log(JSON.stringify({
    uid: a.uid, type: a.type, how: a.how,
    time_ms: Date.parse(a.time), start_ms: Date.parse(a.start), stale_ms: Date.parse(a.stale),
    lat: Number(p.lat), lon: Number(p.lon), hae: Number(p.hae), ce: Number(p.ce), le: Number(p.le),
    course: Number(t.course), speed: Number(t.speed),
    remarks: cot.raw.event.detail?.remarks?._text ?? '',
  }));
});
