#!/usr/bin/env python3
"""dcalnet's per-message code generator: reads idl/dcalnet.idl, writes C++.

  dcalnet_idlgen.py --idl idl/dcalnet.idl --emit plain   --out DIR   structs, JSON, schemas,
                                                                     type registry, link traits
  dcalnet_idlgen.py --idl idl/dcalnet.idl --emit cyclone --out DIR   Cyclone (idlc C types) converters
  dcalnet_idlgen.py --idl idl/dcalnet.idl --emit fastdds --out DIR   Fast DDS (fastddsgen) converters
  dcalnet_idlgen.py --idl idl/dcalnet.idl --emit probe   --out DIR   deterministic test samples

Why a generator of our own: the vendors' generators emit their own types only; the C++ structs
services use (bounded Eigen vectors, enums, std::optional), the converters between them and both
vendors' types, JSON, JSON Schema and test samples must all follow the IDL, and writing them by
hand meant eight edits per field. The IDL subset and the `// @...` annotations are in
idl/README.md; anything else stops the build with file:line.
Files are rewritten only when their content changes (no needless rebuilds).
"""
import argparse
import json
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import idl_model  # noqa: E402
from idl_model import EIGEN, EIGEN_BOUND, PRIMS, IdlError  # noqa: E402

HEADER = ('// Generated from {idl} by idl/codegen/dcalnet_idlgen.py: do not edit; edit the IDL.\n')


# --- naming ---------------------------------------------------------------------------------------
def gen_name(s):
    """The generated C++ struct of an IDL struct (namespace dcalnet::dds)."""
    return f'wire::{s.name}' if s.hook else s.cpp


def public_name(s):
    return s.cpp


def elem_cpp(t):
    if t.kind == 'prim':
        return PRIMS[t.name][0]
    if t.kind == 'string':
        return 'std::string'
    return gen_name(t.struct)


def cpp_type(f):
    m = f.mapping
    t = f.type
    if m == 'scalar':
        return PRIMS[t.name][0]
    if m == 'enum':
        return f.enum.name
    if m in ('string', 'struct'):
        return elem_cpp(t)
    if m == 'eigen':
        return f.ann['cpp']
    if m == 'optional':
        return f'std::optional<{elem_cpp(t.elem)}>'
    return f'std::vector<{elem_cpp(t.elem)}>'


def default_init(f):
    m = f.mapping
    if m == 'scalar':
        if f.type.name in ('double', 'float'):
            return ' = 0.0'
        if f.type.name == 'boolean':
            return ' = false'
        return ' = 0'
    if m == 'enum':
        return f' = {f.enum.name}::{f.enum.values[0]}'
    return ''


def cstr(s):
    return json.dumps(s, ensure_ascii=False)


def write_if_changed(path, text):
    os.makedirs(os.path.dirname(path), exist_ok=True)
    try:
        with open(path, encoding='utf-8') as f:
            if f.read() == text:
                return
    except FileNotFoundError:
        pass
    tmp = path + '.tmp'
    with open(tmp, 'w', encoding='utf-8') as f:
        f.write(text)
    os.replace(tmp, path)


# --- plain structs ----------------------------------------------------------------------------------
def emit_messages(model, idl):
    o = [HEADER.format(idl=idl), '#pragma once\n',
         '// The vendor-neutral C++ form of every dcalnet topic type: what services, control code and\n'
         '// tools see. The DDS drivers convert to and from their vendors\' generated types inside.\n'
         '#include <array>\n#include <cstddef>\n#include <cstdint>\n#include <optional>\n'
         '#include <string>\n#include <string_view>\n#include <vector>\n\n'
         '#include "core/signals.hpp"\n\n',
         'namespace dcalnet::dds {\n\n',
         '/// Names of an IDL enum\'s values, in order (EnumNames<E>::names[i] names value i).\n'
         'template <class E>\nstruct EnumNames;\n\n']
    for e in model.enums:
        if e.doc:
            o.append(f'/// {e.doc}\n')
        o.append(f'enum class {e.name} : std::uint8_t {{ {", ".join(e.values)} }};\n')
        o.append(f'template <>\nstruct EnumNames<{e.name}> {{\n'
                 f'  static constexpr std::array<std::string_view, {len(e.values)}> names{{'
                 + ', '.join(cstr(v) for v in e.values) + '};\n};\n')
    o.append('\n/// The name of an enum value ("" if out of range: a plain struct can hold any octet).\n'
             'template <class E>\nconstexpr std::string_view enum_name(E v) {\n'
             '  const auto i = static_cast<std::size_t>(v);\n'
             '  return i < EnumNames<E>::names.size() ? EnumNames<E>::names[i] : std::string_view{};\n}\n'
             '/// The enum value an octet encodes, if it is one.\n'
             'template <class E>\nconstexpr std::optional<E> enum_from_octet(std::uint8_t v) {\n'
             '  if (v >= EnumNames<E>::names.size()) return std::nullopt;\n'
             '  return static_cast<E>(v);\n}\n'
             '/// The enum value of a name, if it is one.\n'
             'template <class E>\nconstexpr std::optional<E> enum_from_name(std::string_view s) {\n'
             '  for (std::size_t i = 0; i < EnumNames<E>::names.size(); ++i)\n'
             '    if (EnumNames<E>::names[i] == s) return static_cast<E>(i);\n'
             '  return std::nullopt;\n}\n\n')
    for s in model.structs:
        if s.hook:
            o.append(f'namespace wire {{\n/// The wire form of {s.cpp} (IDL {s.idl_name}); {s.cpp} itself is '
                     f'hand-written\n/// ({s.hook}), converted by its to_wire()/from_wire().\n')
        elif s.doc:
            o.append(f'/// {s.doc}\n')
        name = s.name if s.hook else s.cpp
        o.append(f'struct {name} {{\n')
        for f in s.fields:
            doc = []
            if f.key:
                doc.append('key')
            if f.doc:
                doc.append(f.doc)
            o.append(f'  {cpp_type(f)} {f.name}{default_init(f)};'
                     + (f'  ///< {"; ".join(doc)}' if doc else '') + '\n')
        o.append('};\n')
        if s.hook:
            o.append('}  // namespace wire\n}  // namespace dcalnet::dds\n'
                     f'#include "{s.hook}"  // {s.cpp}, to_wire(), from_wire()\nnamespace dcalnet::dds {{\n')
        o.append('\n')
    o.append('}  // namespace dcalnet::dds\n\n')
    o.append('/// Every topic type (an IDL struct no other struct uses), as an X-macro.\n'
             '#define DCALNET_DDS_TOPIC_TYPES(X) ' + ' '.join(f'X({s.cpp})' for s in model.topics()) + '\n')
    return ''.join(o)


# --- JSON -------------------------------------------------------------------------------------------
DOUBLE_SCHEMA = {'anyOf': [{'type': 'number'}, {'enum': ['NaN', 'Infinity', '-Infinity']}]}


def schema_of_elem(t):
    if t.kind == 'prim':
        if t.name in ('double', 'float'):
            return dict(DOUBLE_SCHEMA)
        if t.name == 'boolean':
            return {'type': 'boolean'}
        lo, hi = PRIMS[t.name][1]
        return {'type': 'integer', 'minimum': lo, 'maximum': hi}
    if t.kind == 'string':
        return {'type': 'string'}
    return schema_of_struct(t.struct)


def schema_of_field(f):
    m = f.mapping
    t = f.type
    if m == 'enum':
        sch = {'type': 'string', 'enum': list(f.enum.values)}
    elif m in ('scalar', 'string', 'struct'):
        sch = schema_of_elem(t)
    elif m == 'eigen':
        sch = {'type': 'array', 'items': dict(DOUBLE_SCHEMA), 'maxItems': EIGEN_BOUND[f.ann['cpp']]}
    elif m == 'optional':
        sch = {'anyOf': [{'type': 'null'}, schema_of_elem(t.elem)]}
    else:
        sch = {'type': 'array', 'items': schema_of_elem(t.elem)}
        if t.bound:
            sch['maxItems'] = t.bound
    sch = dict(sch)
    doc = ('key. ' if f.key else '') + f.doc
    if doc.strip():
        sch['description'] = doc.strip().rstrip('.')
    return sch


def schema_of_struct(s):
    sch = {'type': 'object', 'title': s.cpp}
    if s.doc:
        sch['description'] = s.doc
    sch['properties'] = {f.name: schema_of_field(f) for f in s.fields}
    sch['required'] = [f.name for f in s.fields]
    sch['additionalProperties'] = False
    return sch


def top_schema(s):
    sch = {'$schema': 'https://json-schema.org/draft/2020-12/schema', '$id': f'dcalnet:{s.idl_name}'}
    sch.update(schema_of_struct(s))
    return json.dumps(sch, ensure_ascii=False, separators=(',', ':'))


def emit_json_header(model, idl):
    o = [HEADER.format(idl=idl), '#pragma once\n',
         '// JSON of every message type (nlohmann, found by ADL) and its JSON Schema (draft 2020-12).\n'
         '// Doubles are numbers, non-finite ones the strings "NaN", "Infinity", "-Infinity"; enums are\n'
         '// their value names; optional members null or the value. from_json is strict: a missing or\n'
         '// unknown member, a wrong type, an out-of-range integer or an over-long vector is a\n'
         '// JsonError naming the member\'s path (e.g. "JointStateMsg.q[3]").\n'
         '#include <nlohmann/json.hpp>\n\n#include <stdexcept>\n#include <string>\n#include <string_view>\n\n'
         '#include "dds/messages.hpp"\n\nnamespace dcalnet::dds {\n\n'
         'class JsonError : public std::invalid_argument {\n public:\n'
         '  using std::invalid_argument::invalid_argument;\n};\n\n']
    for e in model.enums:
        o.append(f'void to_json(nlohmann::json& j, {e.name} v);\n'
                 f'void from_json(const nlohmann::json& j, {e.name}& v);\n')
    for s in model.structs:
        n = gen_name(s)
        o.append(f'void to_json(nlohmann::json& j, const {n}& m);\n'
                 f'void from_json(const nlohmann::json& j, {n}& m);\n')
        if s.hook:
            o.append(f'void to_json(nlohmann::json& j, const {s.cpp}& m);  ///< as its wire form\n'
                     f'void from_json(const nlohmann::json& j, {s.cpp}& m);\n')
    o.append('\n/// The JSON text of to_json(m).dump(), appended to `out` without building a tree (the hot path\n'
             '/// of tools that keep every sample; dds/json_text.hpp says how each value is written).\n')
    for s in model.structs:
        o.append(f'void append_json(std::string& out, const {gen_name(s)}& m);\n')
        if s.hook:
            o.append(f'void append_json(std::string& out, const {s.cpp}& m);  ///< as its wire form\n')
    o.append('\n/// The JSON Schema of T\'s JSON form, as text (topic types).\n'
             'template <class T>\nstd::string_view json_schema();\n')
    for s in model.topics():
        o.append(f'template <>\nstd::string_view json_schema<{s.cpp}>();\n')
    o.append('\n}  // namespace dcalnet::dds\n')
    return ''.join(o)


def json_write_field(f, src):
    m = f.mapping
    t = f.type
    k = cstr(f.name)
    if m == 'scalar':
        if t.name in ('double', 'float'):
            return f'  j[{k}] = js::number({src});\n'
        return f'  j[{k}] = {src};\n'
    if m in ('enum', 'string'):
        return f'  j[{k}] = {src};\n'
    if m == 'struct':
        return f'  to_json(j[{k}], {src});\n'
    if m == 'eigen' or (m == 'vector' and t.elem.kind == 'prim' and t.elem.name in ('double', 'float')):
        return f'  j[{k}] = js::numbers({src});\n'
    if m == 'vector':
        if t.elem.kind == 'struct':
            return (f'  {{\n    auto& a = j[{k}] = nlohmann::json::array();\n'
                    f'    for (const auto& e : {src}) to_json(a.emplace_back(), e);\n  }}\n')
        return f'  j[{k}] = {src};\n'
    # optional
    if t.elem.kind == 'struct':
        return (f'  if ({src}) to_json(j[{k}], *{src});\n'
                f'  else j[{k}] = nullptr;\n')
    if t.elem.kind == 'prim' and t.elem.name in ('double', 'float'):
        return f'  j[{k}] = {src} ? js::number(*{src}) : nlohmann::json(nullptr);\n'
    return f'  j[{k}] = {src} ? nlohmann::json(*{src}) : nlohmann::json(nullptr);\n'


def json_read_elem(t, src, dst, path):
    """Statement(s) reading JSON `src` into lvalue `dst` of element type t."""
    if t.kind == 'prim':
        if t.name in ('double', 'float'):
            return f'{dst} = static_cast<{PRIMS[t.name][0]}>(js::get_double({src}, {path}));'
        if t.name == 'boolean':
            return f'{dst} = js::get_bool({src}, {path});'
        return f'{dst} = js::get_int<{PRIMS[t.name][0]}>({src}, {path});'
    if t.kind == 'string':
        return f'{dst} = js::get_string({src}, {path});'
    return f'read({src}, {dst}, {path});'


def json_read_field(f, dst):
    m = f.mapping
    t = f.type
    src = f'j.at({cstr(f.name)})'
    path = f'path + {cstr("." + f.name)}'
    if m in ('scalar', 'string', 'struct'):
        return '  ' + json_read_elem(t, src, dst, path) + '\n'
    if m == 'enum':
        return f'  {dst} = js::get_enum<{f.enum.name}>({src}, {path});\n'
    if m == 'eigen':
        return f'  js::get_eigen({src}, {dst}, {path});\n'
    if m == 'vector':
        bound = t.bound or 0
        return (f'  {{\n    const auto& a = js::get_array({src}, {path}, {bound});\n'
                f'    {dst}.resize(a.size());\n'
                f'    for (std::size_t i = 0; i < a.size(); ++i) {{\n'
                f'      ' + json_read_elem(t.elem, 'a[i]', f'{dst}[i]', f'{path} + "[" + std::to_string(i) + "]"')
                + '\n    }\n  }\n')
    # optional
    return (f'  if ({src}.is_null()) {{\n    {dst}.reset();\n  }} else {{\n'
            f'    {dst}.emplace();\n    ' + json_read_elem(t.elem, src, f'*{dst}', path) + '\n  }\n')


def text_write_elem(t, src):
    """Statement appending the JSON text of element `src` of type t."""
    if t.kind == 'prim':
        if t.name in ('double', 'float'):
            return f'jt::append_number(out, static_cast<double>({src}));'
        return f'jt::append_int(out, {src});'
    if t.kind == 'string':
        return f'jt::append_string(out, {src});'
    return f'append_json(out, {src});'


def text_write_field(f, s, first):
    m = f.mapping
    t = f.type
    src = f'm.{f.name}'
    o = f'  jt::key(out, {cstr(f.name)}, {"true" if first else "false"});\n'
    if m in ('scalar', 'string', 'struct'):
        return o + '  ' + text_write_elem(t, src) + '\n'
    if m == 'enum':
        return o + (f'  if (const std::string_view n = enum_name({src}); !n.empty()) jt::append_string(out, n);\n'
                    f'  else (void)js::enum_to_json({src}, {cstr(s.cpp + "." + f.name)});  // throws, as to_json\n')
    if m == 'eigen':
        return o + (f'  out += \'[\';\n  for (Eigen::Index i = 0; i < {src}.size(); ++i) {{\n'
                    f'    if (i) out += \',\';\n    jt::append_number(out, {src}[i]);\n  }}\n  out += \']\';\n')
    if m == 'vector':
        return o + (f'  out += \'[\';\n  for (std::size_t i = 0; i < {src}.size(); ++i) {{\n'
                    f'    if (i) out += \',\';\n    ' + text_write_elem(t.elem, f'{src}[i]') + '\n  }\n  out += \']\';\n')
    # optional
    return o + f'  if ({src}) {{\n    ' + text_write_elem(t.elem, f'*{src}') + '\n  } else {\n    out += "null";\n  }\n'


def emit_json_text(model):
    """append_json: the same value as to_json(m).dump(), keys in nlohmann's (sorted) order."""
    o = []
    for s in model.structs:
        n = gen_name(s)
        o.append(f'\nvoid append_json(std::string& out, const {n}& m) {{\n  out += \'{{\';\n')
        for i, f in enumerate(sorted(s.fields, key=lambda f: f.name.encode())):
            o.append(text_write_field(f, s, i == 0))
        o.append('  out += \'}\';\n}\n')
        if s.hook:
            o.append(f'void append_json(std::string& out, const {s.cpp}& m) {{\n'
                     f'  {n} w;\n  if (const char* why = to_wire(m, w))\n'
                     f'    throw JsonError(std::string({cstr(s.cpp + ": ")}) + why);\n  append_json(out, w);\n}}\n')
    return ''.join(o)


def emit_json_source(model, idl):
    o = [HEADER.format(idl=idl), '#include "dds/json.hpp"\n\n#include <string>\n\n'
         '#include "dds/json_support.hpp"\n#include "dds/json_text.hpp"\n\nnamespace dcalnet::dds {\n'
         'namespace js = json_support;\nnamespace jt = json_text;\n\nnamespace {\n']
    for s in model.structs:
        o.append(f'void read(const nlohmann::json& j, {gen_name(s)}& m, const std::string& path);\n')
    o.append('}  // namespace\n\n')
    for e in model.enums:
        o.append(f'void to_json(nlohmann::json& j, {e.name} v) {{ j = js::enum_to_json(v, {cstr(e.name)}); }}\n'
                 f'void from_json(const nlohmann::json& j, {e.name}& v) {{ v = js::get_enum<{e.name}>(j, {cstr(e.name)}); }}\n')
    for s in model.structs:
        n = gen_name(s)
        o.append(f'\nvoid to_json(nlohmann::json& j, const {n}& m) {{\n  j = nlohmann::json::object();\n')
        for f in s.fields:
            if f.mapping == 'enum':
                o.append(f'  j[{cstr(f.name)}] = js::enum_to_json(m.{f.name}, {cstr(s.cpp + "." + f.name)});\n')
            else:
                o.append(json_write_field(f, f'm.{f.name}'))
        o.append('}\n')
        o.append(f'void from_json(const nlohmann::json& j, {n}& m) {{ read(j, m, {cstr(s.cpp)}); }}\n')
        if s.hook:
            o.append(f'void to_json(nlohmann::json& j, const {s.cpp}& m) {{\n'
                     f'  {n} w;\n  if (const char* why = to_wire(m, w))\n'
                     f'    throw JsonError(std::string({cstr(s.cpp + ": ")}) + why);\n  to_json(j, w);\n}}\n'
                     f'void from_json(const nlohmann::json& j, {s.cpp}& m) {{\n'
                     f'  {n} w;\n  read(j, w, {cstr(s.cpp)});\n  if (const char* why = from_wire(w, m))\n'
                     f'    throw JsonError(std::string({cstr(s.cpp + ": ")}) + why);\n}}\n')
    o.append(emit_json_text(model))
    o.append('\nnamespace {\n')
    for s in model.structs:
        o.append(f'\nvoid read(const nlohmann::json& j, {gen_name(s)}& m, const std::string& path) {{\n'
                 f'  js::check_object(j, {{' + ', '.join(cstr(f.name) for f in s.fields) + '}, path);\n')
        for f in s.fields:
            o.append(json_read_field(f, f'm.{f.name}'))
        o.append('}\n')
    o.append('}  // namespace\n\n')
    for s in model.topics():
        o.append(f'template <>\nstd::string_view json_schema<{s.cpp}>() {{\n'
                 f'  return R"dcalnet_schema({top_schema(s)})dcalnet_schema";\n}}\n')
    o.append('\n}  // namespace dcalnet::dds\n')
    return ''.join(o)


# --- type registry and link traits -----------------------------------------------------------------
def emit_types_header(model, idl):
    o = [HEADER.format(idl=idl), '#pragma once\n',
         '// The run-time type registry: one TypeInfo per topic type (dds/type_info.hpp).\n'
         '#include "dds/messages.hpp"\n#include "dds/type_info.hpp"\n\nnamespace dcalnet::dds {\n\n']
    for s in model.topics():
        o.append(f'template <>\nconst TypeInfo& type_info<{s.cpp}>();\n')
    o.append(f'\ninline constexpr std::size_t kTopicTypeCount = {len(model.topics())};\n')
    o.append('\n}  // namespace dcalnet::dds\n')
    return ''.join(o)


def emit_types_source(model, idl):
    o = [HEADER.format(idl=idl), '#include "dds/types.hpp"\n\n#include <array>\n#include <string>\n\n'
         '#include "dds/json.hpp"\n\nnamespace dcalnet::dds {\nnamespace {\n\n'
         'template <class T>\nTypeInfo make_info(std::string_view name, std::string_view idl_name, std::size_t index,\n'
         '                   std::string (*key)(const void*)) {\n'
         '  TypeInfo t;\n  t.name = name;\n  t.idl_name = idl_name;\n  t.index = index;\n'
         '  t.schema = json_schema<T>();\n  t.create = [] { return static_cast<void*>(new T()); };\n'
         '  t.destroy = [](void* p) noexcept { delete static_cast<T*>(p); };\n'
         '  t.copy = [](const void* from, void* to) { *static_cast<T*>(to) = *static_cast<const T*>(from); };\n'
         '  t.to_json = [](const void* p, nlohmann::json& j) { to_json(j, *static_cast<const T*>(p)); };\n'
         '  t.from_json = [](const nlohmann::json& j, void* p) { from_json(j, *static_cast<T*>(p)); };\n'
         '  t.key = key;\n  return t;\n}\n\n']
    for s in model.topics():
        keys = s.keys()
        parts = []
        for f in keys:
            if f.mapping == 'string':
                parts.append(f'm.{f.name}')
            else:
                parts.append(f'std::to_string(m.{f.name})')
        body = ' + "/" + '.join(parts) if parts else 'std::string()'
        o.append(f'std::string key_{s.name}(const void* p) {{\n'
                 f'  [[maybe_unused]] const auto& m = *static_cast<const {s.cpp}*>(p);\n'
                 f'  return {body};\n}}\n')
    o.append('\nconst std::array<TypeInfo, kTopicTypeCount>& infos() {\n'
             '  static const std::array<TypeInfo, kTopicTypeCount> a{\n')
    for i, s in enumerate(model.topics()):
        o.append(f'      make_info<{s.cpp}>({cstr(s.cpp)}, {cstr(s.idl_name)}, {i}, key_{s.name}),\n')
    o.append('  };\n  return a;\n}\n\n}  // namespace\n\n')
    for i, s in enumerate(model.topics()):
        o.append(f'template <>\nconst TypeInfo& type_info<{s.cpp}>() {{ return infos()[{i}]; }}\n')
    o.append('\nstd::span<const TypeInfo> all_types() { return infos(); }\n')
    o.append('\n}  // namespace dcalnet::dds\n')
    return ''.join(o)


def emit_link_traits(model, idl):
    o = [HEADER.format(idl=idl), '#pragma once\n',
         '// Which member of a message is its sequence number and which its send stamp (IDL\n'
         '// annotations @link_seq, @link_stamp): what the link emulator and the stats collector key on.\n'
         '// Types without a seq get an arrival counter (has_seq = false); without a stamp, no latency.\n'
         '#include <cstdint>\n#include <optional>\n\n#include "dds/messages.hpp"\n\n'
         'namespace dcalnet::dds {\n\ntemplate <class T>\nstruct LinkTraits {\n'
         '  static constexpr bool has_seq = false;\n  static constexpr bool has_stamp = false;\n'
         '  static std::uint64_t seq(const T&) { return 0; }\n'
         '  static std::optional<std::int64_t> send_stamp_ns(const T&) { return std::nullopt; }\n};\n']
    for s in model.topics():
        seq, stamp = s.field_with('link_seq'), s.field_with('link_stamp')
        if not seq and not stamp:
            continue
        o.append(f'\ntemplate <>\nstruct LinkTraits<{s.cpp}> {{\n'
                 f'  static constexpr bool has_seq = {"true" if seq else "false"};\n'
                 f'  static constexpr bool has_stamp = {"true" if stamp else "false"};\n'
                 f'  static std::uint64_t seq(const {s.cpp}& {"m" if seq else ""}) {{ return {"m." + seq.name if seq else "0"}; }}\n'
                 f'  static std::optional<std::int64_t> send_stamp_ns(const {s.cpp}& {"m" if stamp else ""}) {{\n'
                 f'    return {"m." + stamp.name if stamp else "std::nullopt"};\n  }}\n}};\n')
    o.append('\n}  // namespace dcalnet::dds\n')
    return ''.join(o)


# --- Cyclone -----------------------------------------------------------------------------------------
def c_type(s):
    return s.c_name


def cyc_to_c(f, s):
    m, t, n = f.mapping, f.type, f.name
    where = cstr(f'{s.cpp}.{n}')
    if m == 'scalar':
        return f'  c.{n} = m.{n};\n'
    if m == 'enum':
        return f'  c.{n} = static_cast<std::uint8_t>(m.{n});\n'
    if m == 'string':
        return f'  c.{n} = const_cast<char*>(m.{n}.c_str());\n'
    if m == 'struct':
        return f'  if (const char* why = to_c(m.{n}, c.{n}, a)) return why;\n'
    bound = t.bound
    check = (f'  if (m.{n}.size() > {bound}) return {cstr(f"{s.cpp}.{n}: longer than its IDL bound {bound}")};\n'
             if bound and m == 'vector' else '')
    if m == 'eigen' or (m == 'vector' and t.elem.kind == 'prim'):
        return check + f'  alias(c.{n}, m.{n}.data(), m.{n}.size());\n'
    if m == 'vector':
        if t.elem.kind == 'string':
            return (check + f'  {{\n    auto* b = a.alloc<char*>(m.{n}.size());\n'
                    f'    for (std::size_t i = 0; i < m.{n}.size(); ++i) b[i] = const_cast<char*>(m.{n}[i].c_str());\n'
                    f'    alias(c.{n}, b, m.{n}.size());\n  }}\n')
        ce = c_type(t.elem.struct)
        return (check + f'  {{\n    auto* b = a.alloc<{ce}>(m.{n}.size());\n'
                f'    for (std::size_t i = 0; i < m.{n}.size(); ++i)\n'
                f'      if (const char* why = to_c(m.{n}[i], b[i], a)) return why;\n'
                f'    alias(c.{n}, b, m.{n}.size());\n  }}\n')
    # optional
    e = t.elem
    if e.kind == 'prim':
        ce = PRIMS[e.name][0]
        conv = f'*m.{n}'
    elif e.kind == 'string':
        ce = 'char*'
        conv = f'const_cast<char*>(m.{n}->c_str())'
    else:
        ce = c_type(e.struct)
        conv = None
    if conv is not None:
        return (f'  if (m.{n}) {{\n    auto* b = a.alloc<{ce}>(1);\n    b[0] = {conv};\n'
                f'    alias(c.{n}, b, 1);\n  }} else {{\n    alias(c.{n}, static_cast<{ce}*>(nullptr), 0);\n  }}\n')
    return (f'  if (m.{n}) {{\n    auto* b = a.alloc<{ce}>(1);\n'
            f'    if (const char* why = to_c(*m.{n}, b[0], a)) return why;\n'
            f'    alias(c.{n}, b, 1);\n  }} else {{\n    alias(c.{n}, static_cast<{ce}*>(nullptr), 0);\n  }}\n')


def cyc_from_c(f, s):
    m, t, n = f.mapping, f.type, f.name
    if m == 'scalar':
        return f'  m.{n} = c.{n};\n'
    if m == 'enum':
        return (f'  if (const auto v = enum_from_octet<{f.enum.name}>(c.{n})) m.{n} = *v;\n'
                f'  else return {cstr(f"{s.cpp}.{n}: octet is not a {f.enum.name}")};\n')
    if m == 'string':
        return f'  m.{n}.assign(c.{n} != nullptr ? c.{n} : "");\n'
    if m == 'struct':
        return f'  if (const char* why = from_c(c.{n}, m.{n})) return why;\n'
    if m == 'eigen':
        bound = EIGEN[f.ann['cpp']]
        return (f'  if (!wire::assign(m.{n}, c.{n}._buffer, c.{n}._length))\n'
                f'    return {cstr(f"{s.cpp}.{n}: longer than {bound}")};\n')
    check = ''
    if t.bound:
        check = (f'  if (c.{n}._length > {t.bound}) return {cstr(f"{s.cpp}.{n}: longer than its IDL bound {t.bound}")};\n')
    if m == 'vector':
        if t.elem.kind == 'prim':
            return check + f'  m.{n}.assign(c.{n}._buffer, c.{n}._buffer + c.{n}._length);\n'
        if t.elem.kind == 'string':
            return (check + f'  m.{n}.resize(c.{n}._length);\n'
                    f'  for (std::uint32_t i = 0; i < c.{n}._length; ++i)\n'
                    f'    m.{n}[i].assign(c.{n}._buffer[i] != nullptr ? c.{n}._buffer[i] : "");\n')
        return (check + f'  m.{n}.resize(c.{n}._length);\n'
                f'  for (std::uint32_t i = 0; i < c.{n}._length; ++i)\n'
                f'    if (const char* why = from_c(c.{n}._buffer[i], m.{n}[i])) return why;\n')
    e = t.elem
    if e.kind == 'prim':
        get = f'm.{n} = c.{n}._buffer[0];'
    elif e.kind == 'string':
        get = f'm.{n} = std::string(c.{n}._buffer[0] != nullptr ? c.{n}._buffer[0] : "");'
    else:
        get = (f'if (!m.{n}) m.{n}.emplace();\n    if (const char* why = from_c(c.{n}._buffer[0], *m.{n})) return why;')
    return (check + f'  if (c.{n}._length == 0) {{\n    m.{n}.reset();\n  }} else {{\n    {get}\n  }}\n')


def emit_cyclone(model, idl):
    o = [HEADER.format(idl=idl),
         '// Cyclone DDS converters between the plain structs (dds/messages.hpp) and idlc\'s C types.\n'
         '// Writes alias the plain struct\'s memory (strings, vectors) and take sequences of structs from a\n'
         '// per-thread arena, valid until the next conversion on that thread (the driver calls dds_write\n'
         '// right after): no allocation on the steady path. Reads copy out of the reader\'s C sample.\n'
         '#include <cstdint>\n#include <string>\n\n#include "cyclone_types.hpp"\n'
         '#include "dcalnet.h"  // idlc output of idl/dcalnet.idl\n#include "dds/messages.hpp"\n'
         '#include "dds/types.hpp"\n#include "dds/wire.hpp"\n\n'
         'namespace dcalnet::dds::cyclone {\nnamespace {\n\n']
    for s in model.structs:
        o.append(f'const char* to_c(const {gen_name(s)}& m, {c_type(s)}& c, Arena& a);\n'
                 f'const char* from_c(const {c_type(s)}& c, {gen_name(s)}& m);\n')
    for s in model.structs:
        o.append(f'\nconst char* to_c(const {gen_name(s)}& m, {c_type(s)}& c, [[maybe_unused]] Arena& a) {{\n')
        for f in s.fields:
            o.append(cyc_to_c(f, s))
        o.append('  return nullptr;\n}\n')
        o.append(f'const char* from_c(const {c_type(s)}& c, {gen_name(s)}& m) {{\n')
        for f in s.fields:
            o.append(cyc_from_c(f, s))
        o.append('  return nullptr;\n}\n')
    o.append('\n// Type-erased entry points (the driver knows a type by its TypeInfo::index).\n')
    for s in model.topics():
        cs = c_type(s)
        if s.hook:
            o.append(f'const char* erased_to_c_{s.name}(const void* p, void* c) {{\n'
                     f'  thread_local {gen_name(s)} w;  // the wire form; capacity reused\n'
                     f'  if (const char* why = to_wire(*static_cast<const {s.cpp}*>(p), w)) return why;\n'
                     f'  Arena& a = thread_arena();\n  a.reset();\n'
                     f'  return to_c(w, *static_cast<{cs}*>(c), a);\n}}\n'
                     f'const char* erased_from_c_{s.name}(const void* c, void* p) {{\n'
                     f'  thread_local {gen_name(s)} w;\n'
                     f'  if (const char* why = from_c(*static_cast<const {cs}*>(c), w)) return why;\n'
                     f'  return from_wire(w, *static_cast<{s.cpp}*>(p));\n}}\n')
        else:
            o.append(f'const char* erased_to_c_{s.name}(const void* p, void* c) {{\n'
                     f'  Arena& a = thread_arena();\n  a.reset();\n'
                     f'  return to_c(*static_cast<const {s.cpp}*>(p), *static_cast<{cs}*>(c), a);\n}}\n'
                     f'const char* erased_from_c_{s.name}(const void* c, void* p) {{\n'
                     f'  return from_c(*static_cast<const {cs}*>(c), *static_cast<{s.cpp}*>(p));\n}}\n')
    o.append('\n}  // namespace\n\nconst CycloneType& cyclone_type(std::size_t index) {\n'
             '  static const CycloneType table[] = {\n')
    for s in model.topics():
        o.append(f'      {{&{c_type(s)}_desc, erased_to_c_{s.name}, erased_from_c_{s.name}}},\n')
    o.append('  };\n  static_assert(sizeof(table) / sizeof(table[0]) == kTopicTypeCount);\n'
             '  return table[index];\n}\n\n}  // namespace dcalnet::dds::cyclone\n')
    return ''.join(o)


# --- Fast DDS -----------------------------------------------------------------------------------------
def fast_type(s):
    return '::' + s.idl_name


def fast_to(f, s):
    m, t, n = f.mapping, f.type, f.name
    if m == 'scalar':
        return f'  f.{n}(m.{n});\n'
    if m == 'enum':
        return f'  f.{n}(static_cast<std::uint8_t>(m.{n}));\n'
    if m == 'string':
        return f'  f.{n}() = m.{n};\n'
    if m == 'struct':
        return f'  if (const char* why = to_fast(m.{n}, f.{n}())) return why;\n'
    if m == 'eigen':
        return f'  f.{n}().assign(m.{n}.data(), m.{n}.data() + m.{n}.size());\n'
    check = ''
    if t.bound and m == 'vector':
        check = f'  if (m.{n}.size() > {t.bound}) return {cstr(f"{s.cpp}.{n}: longer than its IDL bound {t.bound}")};\n'
    if m == 'vector':
        if t.elem.kind in ('prim', 'string'):
            return check + f'  f.{n}().assign(m.{n}.begin(), m.{n}.end());\n'
        return (check + f'  f.{n}().resize(m.{n}.size());\n'
                f'  for (std::size_t i = 0; i < m.{n}.size(); ++i)\n'
                f'    if (const char* why = to_fast(m.{n}[i], f.{n}()[i])) return why;\n')
    if t.elem.kind in ('prim', 'string'):
        return f'  f.{n}().clear();\n  if (m.{n}) f.{n}().push_back(*m.{n});\n'
    return (f'  f.{n}().resize(m.{n} ? 1 : 0);\n'
            f'  if (m.{n})\n    if (const char* why = to_fast(*m.{n}, f.{n}()[0])) return why;\n')


def fast_from(f, s):
    m, t, n = f.mapping, f.type, f.name
    if m == 'scalar':
        return f'  m.{n} = f.{n}();\n'
    if m == 'enum':
        return (f'  if (const auto v = enum_from_octet<{f.enum.name}>(f.{n}())) m.{n} = *v;\n'
                f'  else return {cstr(f"{s.cpp}.{n}: octet is not a {f.enum.name}")};\n')
    if m == 'string':
        return f'  m.{n} = f.{n}();\n'
    if m == 'struct':
        return f'  if (const char* why = from_fast(f.{n}(), m.{n})) return why;\n'
    if m == 'eigen':
        bound = EIGEN[f.ann['cpp']]
        return (f'  if (!wire::assign(m.{n}, f.{n}().data(), f.{n}().size()))\n'
                f'    return {cstr(f"{s.cpp}.{n}: longer than {bound}")};\n')
    check = ''
    if t.bound:
        check = f'  if (f.{n}().size() > {t.bound}) return {cstr(f"{s.cpp}.{n}: longer than its IDL bound {t.bound}")};\n'
    if m == 'vector':
        if t.elem.kind in ('prim', 'string'):
            return check + f'  m.{n}.assign(f.{n}().begin(), f.{n}().end());\n'
        return (check + f'  m.{n}.resize(f.{n}().size());\n'
                f'  for (std::size_t i = 0; i < m.{n}.size(); ++i)\n'
                f'    if (const char* why = from_fast(f.{n}()[i], m.{n}[i])) return why;\n')
    if t.elem.kind in ('prim', 'string'):
        get = f'm.{n} = f.{n}()[0];'
    else:
        get = f'if (!m.{n}) m.{n}.emplace();\n    if (const char* why = from_fast(f.{n}()[0], *m.{n})) return why;'
    return (check + f'  if (f.{n}().empty()) {{\n    m.{n}.reset();\n  }} else {{\n    {get}\n  }}\n')


def emit_fastdds(model, idl):
    o = [HEADER.format(idl=idl),
         '// Fast DDS converters between the plain structs (dds/messages.hpp) and fastddsgen\'s classes.\n'
         '// Both directions reuse the capacity of their destination: no allocation on the steady path.\n'
         '#include <cstdint>\n#include <string>\n\n#include "dcalnetPubSubTypes.h"  // fastddsgen output\n'
         '#include "dds/messages.hpp"\n#include "dds/types.hpp"\n#include "dds/wire.hpp"\n'
         '#include "fastdds_types.hpp"\n\nnamespace dcalnet::dds::fastdds {\nnamespace {\n\n']
    for s in model.structs:
        o.append(f'const char* to_fast(const {gen_name(s)}& m, {fast_type(s)}& f);\n'
                 f'const char* from_fast(const {fast_type(s)}& f, {gen_name(s)}& m);\n')
    for s in model.structs:
        o.append(f'\nconst char* to_fast(const {gen_name(s)}& m, {fast_type(s)}& f) {{\n')
        for f in s.fields:
            o.append(fast_to(f, s))
        o.append('  return nullptr;\n}\n')
        o.append(f'const char* from_fast(const {fast_type(s)}& f, {gen_name(s)}& m) {{\n')
        for f in s.fields:
            o.append(fast_from(f, s))
        o.append('  return nullptr;\n}\n')
    o.append('\n// Type-erased entry points (the driver knows a type by its TypeInfo::index).\n')
    for s in model.topics():
        ft = fast_type(s)
        if s.hook:
            o.append(f'const char* erased_to_fast_{s.name}(const void* p, void* f) {{\n'
                     f'  thread_local {gen_name(s)} w;  // the wire form; capacity reused\n'
                     f'  if (const char* why = to_wire(*static_cast<const {s.cpp}*>(p), w)) return why;\n'
                     f'  return to_fast(w, *static_cast<{ft}*>(f));\n}}\n'
                     f'const char* erased_from_fast_{s.name}(const void* f, void* p) {{\n'
                     f'  thread_local {gen_name(s)} w;\n'
                     f'  if (const char* why = from_fast(*static_cast<const {ft}*>(f), w)) return why;\n'
                     f'  return from_wire(w, *static_cast<{s.cpp}*>(p));\n}}\n')
        else:
            o.append(f'const char* erased_to_fast_{s.name}(const void* p, void* f) {{\n'
                     f'  return to_fast(*static_cast<const {s.cpp}*>(p), *static_cast<{ft}*>(f));\n}}\n'
                     f'const char* erased_from_fast_{s.name}(const void* f, void* p) {{\n'
                     f'  return from_fast(*static_cast<const {ft}*>(f), *static_cast<{s.cpp}*>(p));\n}}\n')
    o.append('\n}  // namespace\n\nconst FastType& fast_type(std::size_t index) {\n'
             '  static const FastType table[] = {\n')
    for s in model.topics():
        ft = fast_type(s)
        o.append(f'      {{[]() -> eprosima::fastdds::dds::TopicDataType* {{ return new {ft}PubSubType(); }},\n'
                 f'       [] {{ return static_cast<void*>(new {ft}()); }},\n'
                 f'       [](void* p) noexcept {{ delete static_cast<{ft}*>(p); }},\n'
                 f'       erased_to_fast_{s.name}, erased_from_fast_{s.name}}},\n')
    o.append('  };\n  static_assert(sizeof(table) / sizeof(table[0]) == kTopicTypeCount);\n'
             '  return table[index];\n}\n\n}  // namespace dcalnet::dds::fastdds\n')
    return ''.join(o)


# --- probe samples (tests) ---------------------------------------------------------------------------
def probe_index_field(s):
    f = s.field_with('probe_index') or s.field_with('link_seq')
    if f:
        return f
    for f in s.fields:
        if not f.key and f.mapping == 'scalar' and f.type.name in ('unsigned long', 'unsigned long long'):
            return f
    raise IdlError(s.file, s.line, f'{s.name}: no member can carry the probe sample index (add an '
                   'unsigned long (long) member or mark one // @probe_index)')


def probe_gen_field(f, salt):
    m, t, n = f.mapping, f.type, f.name
    if f.key:
        return f'  pr::gen_key(m.{n}, i);\n'
    if m in ('scalar', 'string', 'eigen'):
        return f'  pr::gen(m.{n}, i, salt * 31 + {salt});\n'
    if m == 'enum':
        return f'  pr::gen_enum(m.{n}, i, salt * 31 + {salt}, {len(f.enum.values)});\n'
    if m == 'struct':
        return f'  fill(m.{n}, i, salt * 31 + {salt});\n'
    if m == 'vector':
        bound = t.bound or 0
        if t.elem.kind == 'struct':
            return (f'  m.{n}.resize(pr::length(i, salt * 31 + {salt}, {bound or 4}));\n'
                    f'  for (std::size_t k = 0; k < m.{n}.size(); ++k) fill(m.{n}[k], i * 7 + k, salt * 31 + {salt});\n')
        return f'  pr::gen_vector(m.{n}, i, salt * 31 + {salt}, {bound});\n'
    # optional
    if t.elem.kind == 'struct':
        return (f'  if (pr::present(i, salt * 31 + {salt})) fill(m.{n}.emplace(), i, salt * 31 + {salt});\n'
                f'  else m.{n}.reset();\n')
    return (f'  if (pr::present(i, salt * 31 + {salt})) pr::gen(m.{n}.emplace(), i, salt * 31 + {salt});\n'
            f'  else m.{n}.reset();\n')


def emit_probe(model, idl):
    o = [HEADER.format(idl=idl),
         '// Deterministic samples of every generated type (probe_samples.hpp): sample i is a pure function\n'
         '// of i, so another process can recompute what it should have received and compare bit for bit.\n'
         '// Hooked types (hand-written C++ structs) have hand-written probes.\n'
         '#include <string>\n\n#include "dds/types.hpp"\n#include "probe_samples.hpp"\n#include "probe_support.hpp"\n\n'
         'namespace dcalnet::dds::probe {\nnamespace pr = probe_support;\n\nnamespace {\n']
    plain = [s for s in model.structs if not s.hook]
    for s in plain:
        o.append(f'void fill({s.cpp}& m, std::uint64_t i, std::uint64_t salt);\n'
                 f'void cmp(pr::Cmp& c, const std::string& path, const {s.cpp}& a, const {s.cpp}& b);\n')
    o.append('}  // namespace\n}  // namespace dcalnet::dds::probe\n\n'
             'namespace dcalnet::dds::probe_support {\n')
    for s in plain:
        o.append(f'inline void cmp_elem(Cmp& c, const std::string& path, const {s.cpp}& a, const {s.cpp}& b) '
                 f'{{ probe::cmp(c, path, a, b); }}\n')
    o.append('}  // namespace dcalnet::dds::probe_support\n\nnamespace dcalnet::dds::probe {\nnamespace {\n')
    for s in plain:
        o.append(f'\nvoid fill({s.cpp}& m, std::uint64_t i, [[maybe_unused]] std::uint64_t salt) {{\n')
        for k, f in enumerate(s.fields):
            o.append(probe_gen_field(f, k + 1))
        o.append('}\n')
        o.append(f'void cmp(pr::Cmp& c, const std::string& path, const {s.cpp}& a, const {s.cpp}& b) {{\n')
        for f in s.fields:
            o.append(f'  c.field(path + {cstr("." + f.name)}, a.{f.name}, b.{f.name});\n')
        o.append('}\n')
    o.append('\n}  // namespace\n')
    for s in model.topics():
        if s.hook:
            continue
        idx = probe_index_field(s)
        o.append(f'\ntemplate <>\n{s.cpp} make_sample<{s.cpp}>(std::uint64_t i, const TableShape&) {{\n'
                 f'  {s.cpp} m;\n  fill(m, i, 0);\n  m.{idx.name} = static_cast<decltype(m.{idx.name})>(i);  // carries the index\n'
                 f'  return m;\n}}\n'
                 f'template <>\nstd::uint64_t index_of<{s.cpp}>(const {s.cpp}& s) {{ return s.{idx.name}; }}\n'
                 f'template <>\nstd::string key_of<{s.cpp}>(const {s.cpp}& s) {{ return type_info<{s.cpp}>().key(&s); }}\n'
                 f'template <>\nstd::optional<std::string> diff<{s.cpp}>(const {s.cpp}& a, const {s.cpp}& b) {{\n'
                 f'  pr::Cmp c;\n  cmp(c, {cstr(s.cpp)}, a, b);\n  return c.d;\n}}\n')
    o.append('\n}  // namespace dcalnet::dds::probe\n')
    return ''.join(o)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    ap.add_argument('--idl', required=True)
    ap.add_argument('--idl-name', help='how errors and generated headers name the IDL file')
    ap.add_argument('--emit', required=True, choices=['plain', 'cyclone', 'fastdds', 'probe', 'check'])
    ap.add_argument('--out', help='output directory')
    a = ap.parse_args()
    name = a.idl_name or a.idl
    try:
        model = idl_model.parse(a.idl, name)
        if a.emit == 'check':
            return 0
        out = a.out
        if a.emit == 'plain':
            files = {'dds/messages.hpp': emit_messages(model, name),
                     'dds/json.hpp': emit_json_header(model, name),
                     'dds/types.hpp': emit_types_header(model, name),
                     'dds/link_traits.hpp': emit_link_traits(model, name),
                     'json.cpp': emit_json_source(model, name),
                     'types.cpp': emit_types_source(model, name)}
        elif a.emit == 'cyclone':
            files = {'cyclone_types_gen.cpp': emit_cyclone(model, name)}
        elif a.emit == 'fastdds':
            files = {'fastdds_types_gen.cpp': emit_fastdds(model, name)}
        else:
            for s in model.topics():
                if not s.hook:
                    probe_index_field(s)
            files = {'probe_samples_gen.cpp': emit_probe(model, name)}
        for rel, text in files.items():
            write_if_changed(os.path.join(out, rel), text)
    except IdlError as e:
        print(f'error: {e}', file=sys.stderr)
        return 1
    except OSError as e:
        print(f'error: {e}', file=sys.stderr)
        return 1
    return 0


if __name__ == '__main__':
    sys.exit(main())
