// The independent side of the CDR equality test (test_cdr_equality.cpp): serialises every case of
// cdr_cases.json with @foxglove/rosmsg2-serialization's MessageWriter, from the ROS 2 message definitions
// (.msg, .srv) beside it, as a ROS 2 node would put them on the wire. Service requests and replies get
// rmw_cyclonedds' 16-byte header (uint64 client guid, int64 sequence number) after the encapsulation.
// Before that it checks, and exits 1 naming the first difference:
//   - every @final struct of the IDL files has a ROS 2 definition with the same fields in the same order
//     (names, types, fixed and unbounded arrays); a service's IDL structs start with the header members;
//   - every IDL type has at least one case, and every case names an IDL type;
//   - every case's value holds exactly the fields of its definition, each of the right kind and range.
// usage: node rosmsg2_cdr.js DEFINITIONS_DIR CASES_JSON IDL_DIR OUT_JSON
// OUT_JSON: {"cases": {"<case name>": "<hex of the CDR bytes>"}}
"use strict";
const fs = require("fs");
const path = require("path");
const { parse } = require("@foxglove/rosmsg");
const { MessageWriter } = require("@foxglove/rosmsg2-serialization");

function fail(message) {
  process.stderr.write(`rosmsg2_cdr: ${message}\n`);
  process.exit(1);
}

// ---- ROS 2 definitions: "<pkg>/msg/<Name>" and "<pkg>/srv/<Name>_Request" / "_Response" -> text
function loadDefinitions(root) {
  const texts = new Map();
  for (const pkg of fs.readdirSync(root)) {
    for (const kind of ["msg", "srv"]) {
      const dir = path.join(root, pkg, kind);
      if (!fs.existsSync(dir)) continue;
      for (const file of fs.readdirSync(dir)) {
        const text = fs.readFileSync(path.join(dir, file), "utf8");
        const name = path.basename(file, "." + kind);
        if (kind === "msg") {
          texts.set(`${pkg}/msg/${name}`, text);
          continue;
        }
        const parts = text.split(/^---\s*$/m);
        if (parts.length !== 2) fail(`${pkg}/srv/${file}: expected one '---' line between request and response`);
        texts.set(`${pkg}/srv/${name}_Request`, parts[0]);
        texts.set(`${pkg}/srv/${name}_Response`, parts[1]);
      }
    }
  }
  return texts;
}

const PRIMITIVES = new Set(["bool", "byte", "char", "int8", "uint8", "int16", "uint16", "int32", "uint32", "int64",
  "uint64", "float32", "float64", "string", "wstring"]);
const TIME_TYPES = new Set(["builtin_interfaces/Time", "builtin_interfaces/Duration"]);

// The complex types a definition text names, fully qualified ("pkg/Name"), as ROS 2 resolves them.
function referencedTypes(text, pkg) {
  const out = [];
  for (const raw of text.split("\n")) {
    const line = raw.replace(/#.*/, "").trim();
    if (line === "" || /^\S+\s+[A-Za-z_]\w*\s*=/.test(line)) continue;  // blank, comment, constant
    const base = line.split(/\s+/)[0].replace(/\[.*\]$/, "").replace(/<=\d+$/, "");
    if (PRIMITIVES.has(base)) continue;
    const full = base.includes("/") ? base.replace("/msg/", "/") : base === "Header" ? "std_msgs/Header" : `${pkg}/${base}`;
    if (!TIME_TYPES.has(full)) out.push(full);
  }
  return out;
}

// The full definition of a type as ROS 2 tools write it: its own text, then "MSG: pkg/Name" sections.
function fullDefinition(texts, type) {
  const root = texts.get(type);
  const pkg = type.split("/")[0];
  const seen = new Set();
  const sections = [];
  const visit = (name) => {
    if (seen.has(name)) return;
    seen.add(name);
    const [p, n] = name.split("/");
    const text = texts.get(`${p}/msg/${n}`);
    if (text === undefined) fail(`${type} uses ${name}, which has no definition`);
    sections.push(`================================================================================\nMSG: ${name}\n${text}`);
    referencedTypes(text, p).forEach(visit);
  };
  referencedTypes(root, pkg).forEach(visit);
  return [root, ...sections].join("\n");
}

// ---- IDL: the @final structs of interfaces/idl, by ROS 2 name, with their members in order
function parseIdl(dir) {
  const structs = new Map();
  for (const file of fs.readdirSync(dir).filter((f) => f.endsWith(".idl")).sort()) {
    const src = fs.readFileSync(path.join(dir, file), "utf8").replace(/\/\/.*$/gm, "").replace(/^\s*#.*$/gm, "");
    const tokens = src.match(/@\w+|::|[A-Za-z_]\w*|\d+|[{}<>;\[\],]/g) ?? [];
    let at = 0;
    const modules = [];
    const expect = (t) => {
      if (tokens[at] !== t) fail(`${file}: expected '${t}' at token ${at}, found '${tokens[at]}'`);
      at++;
    };
    const scopedName = () => {
      let name = tokens[at++];
      while (tokens[at] === "::") name += tokens[at++] + tokens[at++];
      return name;
    };
    while (at < tokens.length) {
      const t = tokens[at];
      if (t === "module") {
        modules.push(tokens[at + 1]);
        at += 2;
        expect("{");
      } else if (t === "}") {
        at++;
        expect(";");
        modules.pop();
      } else if (t === "@final") {
        at++;
        expect("struct");
        const name = tokens[at++];
        expect("{");
        const members = [];
        while (tokens[at] !== "}") {
          let type;
          if (tokens[at] === "sequence") {
            at++;
            expect("<");
            type = { sequenceOf: scopedName() };
            expect(">");
          } else {
            type = { base: scopedName() };
          }
          const member = { name: tokens[at++], type };
          if (tokens[at] === "[") {
            at++;
            member.arrayLength = Number(tokens[at++]);
            expect("]");
          }
          expect(";");
          members.push(member);
        }
        at++;
        expect(";");
        if (modules.length !== 3 || modules[2] !== "dds_" || !name.endsWith("_")) {
          fail(`${file}: struct ${modules.join("::")}::${name} is not in the ROS 2 layout pkg::msg|srv::dds_::Name_`);
        }
        structs.set(`${modules[0]}/${modules[1]}/${name.slice(0, -1)}`, { file, members });
      } else if (t.startsWith("@")) {
        fail(`${file}: annotation ${t} outside '@final struct' (plain CDR needs @final, no @key/@optional)`);
      } else {
        fail(`${file}: unexpected '${t}' at token ${at}`);
      }
    }
  }
  return structs;
}

const IDL_PRIMITIVES = { boolean: "bool", octet: "uint8", char: "char", int8: "int8", uint8: "uint8", int16: "int16",
  uint16: "uint16", int32: "int32", uint32: "uint32", int64: "int64", uint64: "uint64", float: "float32",
  double: "float64", string: "string" };

// The ROS 2 field type of an IDL type name: "double" -> "float64", "geometry_msgs::msg::dds_::Point_" ->
// "geometry_msgs/Point", builtin_interfaces' Time -> "time" (as @foxglove/rosmsg parses it).
function rosTypeOfIdl(name) {
  if (IDL_PRIMITIVES[name]) return IDL_PRIMITIVES[name];
  const m = name.match(/^(\w+)::msg::dds_::(\w+)_$/);
  if (!m) return `?${name}`;
  const ros = `${m[1]}/${m[2]}`;
  if (ros === "builtin_interfaces/Time") return "time";
  if (ros === "builtin_interfaces/Duration") return "duration";
  return ros;
}

function compareWithIdl(type, idl, fields) {
  let members = idl.members;
  if (type.includes("/srv/")) {
    const head = members.slice(0, 2).map((m) => `${m.type.base} ${m.name}`).join("; ");
    if (head !== "uint64 client_guid; int64 sequence_number") {
      fail(`${type} (${idl.file}): a service type must start with 'uint64 client_guid; int64 sequence_number', found '${head}'`);
    }
    members = members.slice(2);
  }
  if (members.length !== fields.length) {
    fail(`${type}: the IDL (${idl.file}) has ${members.length} members, the ROS 2 definition ${fields.length} fields`);
  }
  members.forEach((m, i) => {
    const f = fields[i];
    const idlType = rosTypeOfIdl(m.type.base ?? m.type.sequenceOf);
    const idlShape = m.type.sequenceOf ? "[]" : m.arrayLength !== undefined ? `[${m.arrayLength}]` : "";
    const rosShape = f.isArray ? (f.arrayLength !== undefined ? `[${f.arrayLength}]` : "[]") : "";
    if (m.name !== f.name || idlType !== f.type || idlShape !== rosShape) {
      fail(`${type} field ${i}: the IDL (${idl.file}) has '${idlType}${idlShape} ${m.name}', ` +
           `the ROS 2 definition '${f.type}${rosShape} ${f.name}'`);
    }
  });
}

// ---- case values: checked against the definition, converted to what MessageWriter takes
const INT_RANGES = { int8: [-128n, 127n], uint8: [0n, 255n], int16: [-32768n, 32767n], uint16: [0n, 65535n],
  int32: [-2147483648n, 2147483647n], uint32: [0n, 4294967295n], int64: [-(2n ** 63n), 2n ** 63n - 1n],
  uint64: [0n, 2n ** 64n - 1n] };

function convertScalar(type, v, where) {
  if (type === "string") {
    if (typeof v !== "string") fail(`${where}: expected a string`);
    return v;
  }
  if (type === "bool") {
    if (typeof v !== "boolean") fail(`${where}: expected true or false`);
    return v;
  }
  if (type === "float64" || type === "float32") {
    if (typeof v !== "number" || !Number.isFinite(v)) fail(`${where}: expected a finite number`);
    return v;
  }
  if (INT_RANGES[type]) {
    const wide = type.endsWith("64");
    const ok = typeof v === "number" ? Number.isInteger(v) && (wide ? Number.isSafeInteger(v) : true)
                                     : wide && typeof v === "string" && /^-?\d+$/.test(v);
    if (!ok) fail(`${where}: expected an integer${wide ? " (a decimal string beyond 2^53)" : ""}`);
    const b = BigInt(v);
    const [lo, hi] = INT_RANGES[type];
    if (b < lo || b > hi) fail(`${where}: ${v} is outside ${type}`);
    return wide ? b : Number(b);
  }
  fail(`${where}: unsupported field type ${type}`);
}

function convert(definitions, allFields, value, where) {
  const fields = allFields.filter((f) => !f.isConstant);
  if (typeof value !== "object" || value === null || Array.isArray(value)) fail(`${where}: expected an object`);
  const names = fields.map((f) => f.name);
  for (const k of Object.keys(value)) if (!names.includes(k)) fail(`${where}.${k}: no such field`);
  const out = {};
  for (const f of fields) {
    const w = `${where}.${f.name}`;
    if (!(f.name in value)) fail(`${w}: missing`);
    const one = (v, at) => f.type === "time" ? convert(definitions, TIME_FIELDS, v, at)
      : f.isComplex ? convert(definitions, definitions.get(f.type), v, at) : convertScalar(f.type, v, at);
    if (!f.isArray) {
      out[f.name] = one(value[f.name], w);
      continue;
    }
    const arr = value[f.name];
    if (!Array.isArray(arr)) fail(`${w}: expected an array`);
    if (f.arrayLength !== undefined && arr.length !== f.arrayLength) fail(`${w}: expected ${f.arrayLength} elements, found ${arr.length}`);
    const items = arr.map((v, i) => one(v, `${w}[${i}]`));
    out[f.name] = f.type === "uint8" ? Uint8Array.from(items) : f.type === "uint64" ? BigUint64Array.from(items)
      : f.type === "int64" ? BigInt64Array.from(items) : items;
  }
  return out;
}
const TIME_FIELDS = [{ name: "sec", type: "int32" }, { name: "nanosec", type: "uint32" }];

function requestHeader(value, where) {
  const guid = convertScalar("uint64", value.client_guid, `${where}.client_guid`);
  const seq = convertScalar("int64", value.sequence_number, `${where}.sequence_number`);
  const head = Buffer.alloc(16);
  head.writeBigUInt64LE(guid, 0);
  head.writeBigInt64LE(seq, 8);
  const body = { ...value };
  delete body.client_guid;
  delete body.sequence_number;
  return { head, body };
}

function main() {
  const [definitionsDir, casesPath, idlDir, outPath] = process.argv.slice(2);
  if (!outPath) fail("usage: node rosmsg2_cdr.js DEFINITIONS_DIR CASES_JSON IDL_DIR OUT_JSON");
  const texts = loadDefinitions(definitionsDir);
  const idl = parseIdl(idlDir);
  const parsed = new Map();
  for (const type of texts.keys()) {
    let defs;
    try {
      defs = parse(fullDefinition(texts, type), { ros2: true });
    } catch (e) {
      fail(`${type}: @foxglove/rosmsg cannot parse the definition: ${e.message}`);
    }
    parsed.set(type, defs);
  }
  for (const [type, s] of idl) {
    if (!parsed.has(type)) fail(`${type} (${s.file}) has no ROS 2 definition in ${definitionsDir}`);
    compareWithIdl(type, s, parsed.get(type)[0].definitions.filter((f) => !f.isConstant));
  }
  for (const type of parsed.keys()) if (!idl.has(type)) fail(`${type} has a ROS 2 definition but no IDL struct`);

  const cases = JSON.parse(fs.readFileSync(casesPath, "utf8")).cases;
  const covered = new Set(cases.map((c) => c.type));
  for (const type of idl.keys()) if (!covered.has(type)) fail(`${type} has no case in ${casesPath}`);
  const out = {};
  for (const c of cases) {
    const where = `case '${c.name}' (${c.type})`;
    if (!idl.has(c.type)) fail(`${where}: no such IDL type`);
    if (c.name in out) fail(`${where}: a second case with this name`);
    const defs = parsed.get(c.type);
    const byName = new Map(defs.slice(1).map((d) => [d.name, d.definitions]));
    const service = c.type.includes("/srv/");
    const { head, body } = service ? requestHeader(c.value, where) : { head: Buffer.alloc(0), body: c.value };
    const message = convert(byName, defs[0].definitions, body, where);
    const cdr = Buffer.from(new MessageWriter(defs).writeMessage(message));
    out[c.name] = Buffer.concat([cdr.subarray(0, 4), head, cdr.subarray(4)]).toString("hex");
  }
  fs.writeFileSync(outPath, JSON.stringify({ cases: out }, null, 1));
}

main();
