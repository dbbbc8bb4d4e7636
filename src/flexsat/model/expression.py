"""A history given as a formula of the time t (``histories.*.expression``): the text is read
by a whitelist of Python's expression grammar (numbers, t, pi, e, + − * / **, a few functions,
comparisons inside ``a if condition else b``) into a SymPy expression, whose derivatives are
then exact (the rates and accelerations that drivers prescribe, theory (13.15))."""

import ast
import math

from ..errors import ModelError

MAX_LENGTH = 10_000  # characters of one expression
MAX_NODES = 2_000  # of its syntax tree: a hostile file must not exhaust time or memory
ORDERS = 3  # the value, the rate and the acceleration (what drivers prescribe)
FUNCTIONS = ("sin", "cos", "tan", "asin", "acos", "atan", "sinh", "cosh", "tanh", "exp", "log",
             "sqrt")
CONSTANTS = ("pi", "e")
GRAMMAR = ("numbers, the time t, the constants pi and e, + - * / ** and parentheses, the "
           f"functions {', '.join(FUNCTIONS)}, and 'a if condition else b' with comparisons "
           "(<, <=, >, >=) joined by and/or")


def compile_expression(text, where):
    """The formula ``text`` and its first and second time derivatives, as functions of t that
    return floats; ModelError at ``where`` if the text is not a formula of t in GRAMMAR."""
    import sympy

    if len(text) > MAX_LENGTH:
        raise ModelError(where, f"longer than {MAX_LENGTH} characters")
    try:
        tree = ast.parse(text.strip(), mode="eval")
    except SyntaxError as err:
        raise ModelError(where, f"not a formula ({err.msg} at character {err.offset}): "
                         f"{GRAMMAR}") from None
    except (RecursionError, MemoryError, ValueError):
        raise ModelError(where, "not a formula (nested too deeply or a null byte)") from None
    if sum(1 for _ in ast.walk(tree)) > MAX_NODES:
        raise ModelError(where, f"more than {MAX_NODES} terms")
    t = sympy.Symbol("t", real=True)
    try:
        expr = _Translator(sympy, t, where).value(tree.body)
        return tuple(_float_function(sympy.lambdify(t, sympy.diff(expr, t, k), modules="math"))
                     for k in range(ORDERS))
    except RecursionError:
        raise ModelError(where, "not a formula (nested too deeply)") from None
    except (TypeError, ValueError, ArithmeticError) as err:  # what SymPy cannot take
        raise ModelError(where, f"not a formula of t ({err})") from None


def _float_function(f):
    return lambda t: _real(f, t)


def _real(f, t):
    """f(t) as a float; NaN where the formula has no real value there (log of a negative
    number, an overflow, a division by zero)."""
    try:
        value = f(float(t))
        return float(value)
    except (ValueError, OverflowError, ZeroDivisionError, TypeError):
        return math.nan


class _Translator:
    """Python's syntax tree of a formula → SymPy, refusing every construct outside GRAMMAR."""

    _BINARY = {ast.Add: "__add__", ast.Sub: "__sub__", ast.Mult: "__mul__",
               ast.Div: "__truediv__", ast.Pow: "__pow__"}
    _COMPARE = {ast.Lt: "Lt", ast.LtE: "Le", ast.Gt: "Gt", ast.GtE: "Ge"}

    def __init__(self, sympy, t, where):
        self.sp, self.t, self.where = sympy, t, where

    def refuse(self, what):
        raise ModelError(self.where, f"{what} is not allowed in a formula: {GRAMMAR}")

    def fold(self, compute):
        """A constant part of the formula, evaluated in double precision."""
        try:
            value = compute()
        except (OverflowError, ValueError, ZeroDivisionError):
            value = math.nan
        if not isinstance(value, float) or not math.isfinite(value):
            raise ModelError(self.where, "has a constant part without a finite real value "
                             "(an overflow, a division by zero or a logarithm of a negative "
                             "number)")
        return self.sp.Float(value)

    def value(self, node):
        """A number-valued node."""
        sp = self.sp
        if isinstance(node, ast.Constant):
            if isinstance(node.value, bool) or not isinstance(node.value, (int, float)):
                self.refuse(f"the constant {node.value!r}")
            if not math.isfinite(node.value):
                raise ModelError(self.where, f"has a number out of range, {node.value}")
            return sp.Float(float(node.value))
        if isinstance(node, ast.Name):
            if node.id == "t":
                return self.t
            if node.id in CONSTANTS:
                return sp.Float(math.pi if node.id == "pi" else math.e)
            self.refuse(f"the name {node.id!r}")
        if isinstance(node, ast.BinOp) and type(node.op) in self._BINARY:
            left, right = self.value(node.left), self.value(node.right)
            op = self._BINARY[type(node.op)]
            if left.is_Number and right.is_Number:  # in doubles: SymPy's arbitrary exponents
                return self.fold(lambda: getattr(float(left), op)(float(right)))  # can hang
            return getattr(left, op)(right)
        if isinstance(node, ast.UnaryOp) and isinstance(node.op, (ast.USub, ast.UAdd)):
            operand = self.value(node.operand)
            return -operand if isinstance(node.op, ast.USub) else operand
        if isinstance(node, ast.Call):
            name = node.func.id if isinstance(node.func, ast.Name) else None
            if name not in FUNCTIONS or node.keywords or len(node.args) != 1:
                self.refuse(f"the call {ast.unparse(node)!r}")
            arg = self.value(node.args[0])
            if arg.is_Number:
                return self.fold(lambda: getattr(math, name)(float(arg)))
            return getattr(sp, name)(arg)
        if isinstance(node, ast.IfExp):
            return sp.Piecewise((self.value(node.body), self.condition(node.test)),
                                (self.value(node.orelse), True))
        self.refuse(f"{ast.unparse(node)!r}")

    def condition(self, node):
        """A truth-valued node: comparisons of values, joined by and/or."""
        sp = self.sp
        if isinstance(node, ast.BoolOp):
            parts = [self.condition(v) for v in node.values]
            return sp.And(*parts) if isinstance(node.op, ast.And) else sp.Or(*parts)
        if isinstance(node, ast.Compare) and all(type(op) in self._COMPARE for op in node.ops):
            terms = [self.value(node.left)] + [self.value(c) for c in node.comparators]
            return sp.And(*(getattr(sp, self._COMPARE[type(op)])(a, b)
                            for op, a, b in zip(node.ops, terms, terms[1:])))
        self.refuse(f"the condition {ast.unparse(node)!r}")
