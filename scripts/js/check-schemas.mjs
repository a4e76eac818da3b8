// Every JSON Schema wsan writes, compiled in Ajv's default strict mode, and everything
// written against them validated:
//   - every channel schema of every trace given, and every message of those traces;
//   - the scenario and sweep schemas (`wsan schema scenario|sweep`), every shipped config
//     converted from TOML to JSON and validated, and mutants of each (an unknown key, a
//     value of the wrong type) refused.
//
//   node scripts/js/check-schemas.mjs --scenario S.json --sweep W.json \
//     --scenarios A.toml ... --sweeps B.toml ... --traces T.mcap ...
import { open, readFile } from "node:fs/promises";
import Ajv2020 from "ajv/dist/2020.js";
import { McapIndexedReader } from "@mcap/core";
import { FileHandleReadable } from "@mcap/nodejs";
import { loadDecompressHandlers } from "@mcap/support";
import { parse as parseToml } from "smol-toml";

const lists = { traces: [], scenarios: [], sweeps: [] };
const schemaFiles = {};
let current = null;
for (const a of process.argv.slice(2)) {
  if (a.startsWith("--")) {
    current = a.slice(2);
    if (!(current in lists) && current !== "scenario" && current !== "sweep") {
      console.error(`check-schemas: unknown option '${a}'`);
      process.exit(2);
    }
  } else if (current === "scenario" || current === "sweep") {
    schemaFiles[current] = a;
    current = null;
  } else if (current in lists) {
    lists[current].push(a);
  } else {
    console.error(`check-schemas: '${a}' follows no option`);
    process.exit(2);
  }
}

let failures = 0;
const fail = (msg) => {
  console.error(`FAIL ${msg}`);
  failures += 1;
};
const errorsOf = (validate) =>
  validate.errors.map((e) => `${e.instancePath || "/"} ${e.message}`).join("; ");

// One Ajv per schema: wsan's schemas share `$defs` names, never ids.
const compile = (schema, what) => {
  try {
    return new Ajv2020({ strict: true, allErrors: true }).compile(schema);
  } catch (e) {
    fail(`${what}: the schema does not compile in strict mode: ${e.message}`);
    return null;
  }
};

// Traces: every channel's schema, every message.
const decoder = new TextDecoder();
const handlers = await loadDecompressHandlers();
for (const path of lists.traces) {
  const file = await open(path);
  const reader = await McapIndexedReader.Initialize({
    readable: new FileHandleReadable(file),
    decompressHandlers: handlers,
  });
  const validators = new Map();
  for (const [id, s] of reader.schemasById) {
    if (s.encoding !== "jsonschema") fail(`${path}: schema ${s.name} is ${s.encoding}`);
    const schema = JSON.parse(decoder.decode(s.data));
    if (schema.title !== s.name) fail(`${path}: schema ${s.name} is titled '${schema.title}'`);
    validators.set(id, { name: s.name, validate: compile(schema, `${path}: ${s.name}`) });
  }
  let n = 0;
  for await (const m of reader.readMessages()) {
    const { name, validate } = validators.get(reader.channelsById.get(m.channelId).schemaId);
    n += 1;
    if (validate && !validate(JSON.parse(decoder.decode(m.data)))) {
      fail(`${path}: message ${n} (${name}) does not match its schema: ${errorsOf(validate)}`);
      break;
    }
  }
  const expected = reader.statistics?.messageCount;
  if (BigInt(n) !== expected) fail(`${path}: read ${n} messages, statistics say ${expected}`);
  console.log(`${path}: ${validators.size} schemas compile strict, ${n} messages valid`);
  await file.close();
}

// The first path to a number in `value`, depth first, or null.
const numberPath = (value, path = []) => {
  if (typeof value === "number") return path;
  if (value && typeof value === "object") {
    for (const [k, v] of Object.entries(value)) {
      const p = numberPath(v, [...path, k]);
      if (p) return p;
    }
  }
  return null;
};
const setAt = (value, path, leaf) => {
  const copy = structuredClone(value);
  let o = copy;
  for (const k of path.slice(0, -1)) o = o[k];
  o[path[path.length - 1]] = leaf;
  return copy;
};
// TOML dates and the like never appear in wsan's configs; JSON is what validators see.
const toJson = (toml) => JSON.parse(JSON.stringify(toml));

for (const kind of ["scenario", "sweep"]) {
  const files = lists[kind === "scenario" ? "scenarios" : "sweeps"];
  if (!files.length) continue;
  if (!schemaFiles[kind]) {
    fail(`--${kind} SCHEMA.json is needed for --${kind}s`);
    continue;
  }
  const validate = compile(JSON.parse(await readFile(schemaFiles[kind], "utf8")), `${kind} schema`);
  if (!validate) continue;
  for (const path of files) {
    const config = toJson(parseToml(await readFile(path, "utf8")));
    if (!validate(config)) {
      fail(`${path}: refused by the ${kind} schema: ${errorsOf(validate)}`);
      continue;
    }
    const unknown = { ...config, no_such_key: 1 };
    if (validate(unknown)) fail(`${path}: the ${kind} schema takes an unknown top-level key`);
    const table = Object.keys(config).find(
      (k) => config[k] && typeof config[k] === "object" && !Array.isArray(config[k]),
    );
    if (table && validate(setAt(config, [table, "no_such_key"], 1)))
      fail(`${path}: the ${kind} schema takes an unknown key in [${table}]`);
    const num = numberPath(config);
    if (num && validate(setAt(config, num, "a string")))
      fail(`${path}: the ${kind} schema takes a string for ${num.join(".")}`);
    console.log(`${path}: valid; an unknown key and a wrong type (${num?.join(".")}) refused`);
  }
}

if (failures) {
  console.error(`${failures} schema check(s) failed`);
  process.exit(1);
}
console.log("every schema compiles strict and everything written against it is valid");
