// texkit/core/export.h: which symbols libtexkit exports.
//
// libtexkit is built with hidden visibility by default (CXX_VISIBILITY_PRESET hidden,
// VISIBILITY_INLINES_HIDDEN): it exports only what the public headers declare between
// TEXKIT_PUBLIC_BEGIN and TEXKIT_PUBLIC_END (each public header wraps its
// `namespace texkit { ... }` in them). Private headers (lib/src) and .cpp files declare
// in plain `namespace texkit { ... }`, so their symbols stay inside the library.
//
// A pragma rather than `namespace texkit __attribute__((visibility("default")))`:
// clang applies a namespace's attribute only to the declarations inside that block, so
// a public function defined later in a plain `namespace texkit` block of a .cpp file
// came out hidden; GCC and clang both keep the visibility that the pragma gave a
// function's first declaration. Consumers need no define: the pragma only says
// "default visibility", which is what they have anyway.
#pragma once

#define TEXKIT_PUBLIC_BEGIN _Pragma("GCC visibility push(default)")
#define TEXKIT_PUBLIC_END _Pragma("GCC visibility pop")
