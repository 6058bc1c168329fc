"""A tokenizer, recursive-descent parser and evaluator for the Structured Text subset vavlab emits.

Independent of vavlab's exporter: it knows IEC 61131-3 syntax only. Subset:

    fb        := FUNCTION_BLOCK ident var_block* stmt* END_FUNCTION_BLOCK
    var_block := (VAR_INPUT | VAR_OUTPUT) decl* END_VAR
    decl      := ident ':' (REAL | INT) ';'
    stmt      := if_stmt | assign
    assign    := ident ':=' literal ';'
    if_stmt   := IF cond THEN stmt* { ELSIF cond THEN stmt* } [ ELSE stmt* ] END_IF ';'
    cond      := TRUE | cmp { AND cmp }
    cmp       := ident ('<=' | '>' | '<' | '>=' | '=') literal
    literal   := ['-'] (REAL_LITERAL | INT_LITERAL)

Comments ``(* ... *)`` are skipped. Semantic checks: names declared once, comparisons read
inputs, assignments write outputs, REAL outputs get REAL literals (with a decimal point) and
INT outputs integer literals. REAL arithmetic is float32 (IEC 61131-3 REAL is 32 bit).
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field

import numpy as np

KEYWORDS = {
    "FUNCTION_BLOCK",
    "END_FUNCTION_BLOCK",
    "VAR_INPUT",
    "VAR_OUTPUT",
    "END_VAR",
    "REAL",
    "INT",
    "IF",
    "THEN",
    "ELSIF",
    "ELSE",
    "END_IF",
    "AND",
    "TRUE",
}
_TOKEN = re.compile(
    r"(?P<ws>\s+)|(?P<comment>\(\*.*?\*\))|(?P<real>\d+\.\d+(?:[eE][+-]?\d+)?)|(?P<int>\d+)"
    r"|(?P<ident>[A-Za-z_][A-Za-z0-9_]*)|(?P<op>:=|<=|>=|<|>|=|:|;|-)",
    re.S,
)


class STSyntaxError(ValueError):
    pass


@dataclass
class Token:
    kind: str  # "kw", "ident", "real", "int", "op", "eof"
    text: str
    pos: int


def tokenize(src: str) -> list[Token]:
    out, i = [], 0
    while i < len(src):
        m = _TOKEN.match(src, i)
        if not m:
            raise STSyntaxError(f"unexpected character {src[i]!r} at {i}")
        kind = m.lastgroup
        text = m.group()
        if kind == "ident" and text.upper() in KEYWORDS:
            out.append(Token("kw", text.upper(), i))
        elif kind not in ("ws", "comment"):
            out.append(Token(kind, text, i))
        i = m.end()
    out.append(Token("eof", "", len(src)))
    return out


@dataclass
class Cmp:
    name: str
    op: str
    value: float
    text: str


@dataclass
class Assign:
    name: str
    value: float
    is_real: bool


@dataclass
class If:
    branches: list[tuple[list[Cmp] | None, list]]  # (conditions or None for ELSE, statements)


@dataclass
class FunctionBlock:
    name: str
    inputs: dict[str, str] = field(default_factory=dict)
    outputs: dict[str, str] = field(default_factory=dict)
    body: list = field(default_factory=list)


class Parser:
    def __init__(self, src: str) -> None:
        self.toks = tokenize(src)
        self.i = 0

    def peek(self) -> Token:
        return self.toks[self.i]

    def take(self, kind: str, text: str | None = None) -> Token:
        t = self.peek()
        if t.kind != kind or (text is not None and t.text != text):
            raise STSyntaxError(f"expected {text or kind} at {t.pos}, found {t.text!r}")
        self.i += 1
        return t

    def at(self, kind: str, text: str | None = None) -> bool:
        t = self.peek()
        return t.kind == kind and (text is None or t.text == text)

    def parse(self) -> FunctionBlock:
        self.take("kw", "FUNCTION_BLOCK")
        fb = FunctionBlock(self.take("ident").text)
        while self.at("kw", "VAR_INPUT") or self.at("kw", "VAR_OUTPUT"):
            target = fb.inputs if self.take("kw").text == "VAR_INPUT" else fb.outputs
            while self.at("ident"):
                name = self.take("ident").text
                self.take("op", ":")
                typ = self.take("kw").text
                if typ not in ("REAL", "INT"):
                    raise STSyntaxError(f"type {typ} not in the subset")
                self.take("op", ";")
                if name in fb.inputs or name in fb.outputs:
                    raise STSyntaxError(f"{name} declared twice")
                target[name] = typ
            self.take("kw", "END_VAR")
        fb.body = self.statements(fb, stop={"END_FUNCTION_BLOCK"})
        self.take("kw", "END_FUNCTION_BLOCK")
        self.take("eof")
        return fb

    def statements(self, fb: FunctionBlock, stop: set[str]) -> list:
        out = []
        while not (self.peek().kind == "kw" and self.peek().text in stop):
            if self.at("kw", "IF"):
                out.append(self.if_stmt(fb))
            else:
                out.append(self.assign(fb))
        return out

    def if_stmt(self, fb: FunctionBlock) -> If:
        self.take("kw", "IF")
        branches = []
        cond = self.cond(fb)
        self.take("kw", "THEN")
        branches.append((cond, self.statements(fb, {"ELSIF", "ELSE", "END_IF"})))
        while self.at("kw", "ELSIF"):
            self.take("kw")
            cond = self.cond(fb)
            self.take("kw", "THEN")
            branches.append((cond, self.statements(fb, {"ELSIF", "ELSE", "END_IF"})))
        if self.at("kw", "ELSE"):
            self.take("kw")
            branches.append((None, self.statements(fb, {"END_IF"})))
        self.take("kw", "END_IF")
        self.take("op", ";")
        return If(branches)

    def cond(self, fb: FunctionBlock) -> list[Cmp]:
        if self.at("kw", "TRUE"):
            self.take("kw")
            return []
        out = [self.cmp(fb)]
        while self.at("kw", "AND"):
            self.take("kw")
            out.append(self.cmp(fb))
        return out

    def cmp(self, fb: FunctionBlock) -> Cmp:
        name = self.take("ident").text
        if name not in fb.inputs:
            raise STSyntaxError(f"comparison reads {name}, not a VAR_INPUT")
        op = self.take("op").text
        if op not in ("<=", ">", "<", ">=", "="):
            raise STSyntaxError(f"{op!r} is not a comparison")
        value, text, is_real = self.literal()
        if not is_real:
            raise STSyntaxError(f"REAL input {name} compared with integer literal {text}")
        return Cmp(name, op, value, text)

    def assign(self, fb: FunctionBlock) -> Assign:
        name = self.take("ident").text
        if name not in fb.outputs:
            raise STSyntaxError(f"assignment to {name}, not a VAR_OUTPUT")
        self.take("op", ":=")
        value, text, is_real = self.literal()
        if is_real != (fb.outputs[name] == "REAL"):
            raise STSyntaxError(f"{fb.outputs[name]} output {name} assigned literal {text}")
        self.take("op", ";")
        return Assign(name, value, is_real)

    def literal(self) -> tuple[float, str, bool]:
        sign = ""
        if self.at("op", "-"):
            self.take("op")
            sign = "-"
        t = self.peek()
        if t.kind not in ("real", "int"):
            raise STSyntaxError(f"expected a number at {t.pos}, found {t.text!r}")
        self.i += 1
        text = sign + t.text
        return (float(np.float32(text)) if t.kind == "real" else float(int(text))), text, t.kind == "real"


def parse(src: str) -> FunctionBlock:
    return Parser(src).parse()


_OPS = {"<=": np.less_equal, ">": np.greater, "<": np.less, ">=": np.greater_equal, "=": np.equal}


def evaluate(fb: FunctionBlock, inputs: dict[str, float]) -> dict[str, float]:
    """Run the function block once (REAL in float32)."""
    env = {k: np.float32(inputs[k]) for k in fb.inputs}
    out: dict[str, float] = {}

    def run(stmts: list) -> None:
        for s in stmts:
            if isinstance(s, Assign):
                out[s.name] = float(np.float32(s.value)) if s.is_real else int(s.value)
            else:
                for cond, body in s.branches:
                    if cond is None or all(_OPS[c.op](env[c.name], np.float32(c.value)) for c in cond):
                        run(body)
                        break

    run(fb.body)
    return out
