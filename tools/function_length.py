#!/usr/bin/env python3
"""Function bodies longer than N lines in C++ sources (brace matching that skips comments,
strings and raw strings, and tells functions from namespaces, classes and initialisers).

    function_length.py N DIR...   lists every function over N lines; exit 1 if there is one

A reader should hold a function in their head: plumb keeps every function in src/ and apps/
at 120 lines or fewer (CTest runs this as lint.FunctionLength)."""
import re, sys, os
N = int(sys.argv[1]) if len(sys.argv) > 1 else 120
roots = sys.argv[2:] or ['src', 'apps']
found = 0
def strip(text):
    out = []; i = 0; n = len(text)
    while i < n:
        c = text[i]
        if text.startswith('//', i):
            j = text.find('\n', i); j = n if j < 0 else j; out.append(' ' * (j - i)); i = j
        elif text.startswith('/*', i):
            j = text.find('*/', i + 2); j = n if j < 0 else j + 2
            out.append(re.sub(r'[^\n]', ' ', text[i:j])); i = j
        elif text.startswith('R"', i):
            m = re.match(r'R"([^(]*)\(', text[i:]); d = m.group(1)
            j = text.find(')' + d + '"', i); j = n if j < 0 else j + len(d) + 2
            out.append(re.sub(r'[^\n]', ' ', text[i:j])); i = j
        elif c == '"' or (c == "'" and not (i > 0 and text[i-1].isalnum())):
            j = i + 1
            while j < n and text[j] != c:
                j += 2 if text[j] == '\\' else 1
            out.append(' ' * (j + 1 - i)); i = j + 1
        else:
            out.append(c); i += 1
    return ''.join(out)
for root in roots:
    for dp, _, fs in os.walk(root):
        for f in fs:
            if not f.endswith(('.cpp', '.hpp')): continue
            p = os.path.join(dp, f); t = strip(open(p).read())
            stack = []  # (kind, line, name)
            line = 1; last = 0
            for i, c in enumerate(t):
                if c == '\n': line += 1
                elif c == '{':
                    head = t[last:i]
                    kind = 'block'
                    h = head.strip().split('\n')[-3:]
                    hs = ' '.join(h)
                    if re.search(r'\b(namespace|class|struct|enum|union)\b[^;()]*$', hs) or not any(k == 'func' for k, _, _ in stack) and re.search(r'=\s*$', hs):
                        kind = 'scope'
                    elif not any(k == 'func' for k, _, _ in stack) and re.search(r'\)\s*(const|override|noexcept|final|->[^{;]*|\s)*$', hs):
                        kind = 'func'
                    name = re.findall(r'([\w:~]+)\s*\(', hs)
                    stack.append((kind, line, name[0] if name else hs[-40:]))
                    last = i + 1
                elif c == '}':
                    if stack:
                        k, l0, nm = stack.pop()
                        if k == 'func' and line - l0 + 1 > N:
                            print(f'{p}:{l0}: {nm}: {line - l0 + 1} lines (at most {N})')
                            found += 1
                    last = i + 1
                elif c == ';':
                    last = i + 1
if found:
    print(f'{found} functions longer than {N} lines: split them into named phases')
sys.exit(1 if found else 0)
