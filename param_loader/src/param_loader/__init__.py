"""The stack's one strict parameter loader for Python (docs/CONTRACTS.md 8.1).

Same rules as the C++ header `param_loader/strict_loader.h`: every key is required (its default lives
once, in the package's YAML); a missing key, a wrong type (an int is accepted for a float, nothing
else is converted), a non-finite or out-of-range value, a value outside its choices, or a key under
the node's private namespace that nobody reads (a typo) is an error naming the key and the value.
`finish()` logs every loaded value once and raises `ParamError` listing every problem.

    p = StrictLoader.from_rospy("trajectory_node")     # reads rospy.get_param("~")
    rate_hz = p.float("rate_hz", above=0.0)
    frame = p.str("world_frame", non_empty=True)
    mode = p.choice("mode", ("reactive", "predictive"))
    turbine = p.turbine("turbine")                      # every dimension, one validator
    p.finish()                                          # raises ParamError

    load_or_exit(lambda p: MyConfig(...), "my_node")    # a node: log the errors, exit status 2

The rules work on a plain dict (the private namespace), so they are unit-tested without a master.
"""
import math
import sys

__all__ = ["ParamError", "StrictLoader", "load_or_exit"]


class ParamError(ValueError):
    """Raised by StrictLoader.finish(); `problems` lists one line per bad key."""

    def __init__(self, node, problems):
        self.node = node
        self.problems = list(problems)
        super().__init__(f"{node}: invalid parameters, NOT starting:\n  " + "\n  ".join(self.problems))


_MISSING = object()


class StrictLoader:
    def __init__(self, tree, node="node", namespace="~"):
        if tree is None:
            tree = {}
        if not isinstance(tree, dict):
            raise TypeError("the parameter tree must be a dict (the node's private namespace)")
        self.tree = tree
        self.node = node
        self.namespace = namespace
        self.values = {}
        self._used = set()
        self._problems = []

    @classmethod
    def from_rospy(cls, node=None):
        import rospy  # only here: the rules themselves need no ROS

        ns = rospy.get_name() + "/"
        try:
            tree = rospy.get_param("~")
        except KeyError:
            tree = {}
        return cls(tree if isinstance(tree, dict) else {}, node or rospy.get_name(), ns)

    # ------------------------------------------------------------------ lookup
    def _find(self, key):
        self._used.add(key)
        v = self.tree
        for part in key.split("/"):
            if not isinstance(v, dict) or part not in v:
                self._problems.append(
                    f"{key}: required parameter missing under {self.namespace} "
                    "(its default belongs in the package's YAML)")
                return _MISSING
            v = v[part]
        return v

    def _fail(self, key, value, why):
        self._problems.append(f"{key} = {value!r}: {why}")
        return None

    def _ok(self, key, value):
        self.values[key] = value
        return value

    # ------------------------------------------------------------------ typed getters
    def bool(self, key):
        v = self._find(key)
        if v is _MISSING:
            return None
        if not isinstance(v, bool):
            return self._fail(key, v, f"wrong type: {type(v).__name__}, expected a bool")
        return self._ok(key, v)

    def _number(self, key, integer, minimum, maximum, above, below):
        v = self._find(key)
        if v is _MISSING:
            return None
        if isinstance(v, bool) or not isinstance(v, (int, float)) or (integer and not isinstance(v, int)):
            return self._fail(key, v, f"wrong type: {type(v).__name__}, expected "
                              + ("an integer" if integer else "a number"))
        if not math.isfinite(v):
            return self._fail(key, v, "must be a finite number")
        if minimum is not None and v < minimum:
            return self._fail(key, v, f"must be >= {minimum}")
        if maximum is not None and v > maximum:
            return self._fail(key, v, f"must be <= {maximum}")
        if above is not None and not v > above:
            return self._fail(key, v, f"must be > {above}")
        if below is not None and not v < below:
            return self._fail(key, v, f"must be < {below}")
        return self._ok(key, v if integer else float(v))

    def float(self, key, minimum=None, maximum=None, above=None, below=None):
        return self._number(key, False, minimum, maximum, above, below)

    def int(self, key, minimum=None, maximum=None, above=None, below=None):
        return self._number(key, True, minimum, maximum, above, below)

    def str(self, key, non_empty=False):
        v = self._find(key)
        if v is _MISSING:
            return None
        if not isinstance(v, str):
            return self._fail(key, v, f"wrong type: {type(v).__name__}, expected a string")
        if non_empty and not v:
            return self._fail(key, v, "must not be empty")
        return self._ok(key, v)

    def choice(self, key, choices):
        v = self.str(key)
        if v is None:
            return None
        if v not in choices:
            self.values.pop(key, None)
            return self._fail(key, v, "must be one of {" + ", ".join(choices) + "}")
        return v

    def float_list(self, key, length=None, minimum=None, maximum=None):
        v = self._find(key)
        if v is _MISSING:
            return None
        if not isinstance(v, list):
            return self._fail(key, v, f"wrong type: {type(v).__name__}, expected a list")
        if length is not None and len(v) != length:
            return self._fail(key, v, f"must be a list of {length} numbers")
        out = []
        for x in v:
            if isinstance(x, bool) or not isinstance(x, (int, float)) or not math.isfinite(x):
                return self._fail(key, v, "must be a list of finite numbers")
            if (minimum is not None and x < minimum) or (maximum is not None and x > maximum):
                return self._fail(key, v, f"every element must be in [{minimum}, {maximum}]")
            out.append(float(x))
        return self._ok(key, out)

    def str_list(self, key):
        v = self._find(key)
        if v is _MISSING:
            return None
        if not isinstance(v, list) or not all(isinstance(x, str) for x in v):
            return self._fail(key, v, "must be a list of strings")
        return self._ok(key, list(v))

    def turbine(self, prefix="turbine"):
        """The turbine of docs/CONTRACTS.md section 2: every dimension of turbine_description's
        schema under `prefix/`, each required and typed (the launch files load a
        config/turbines/*.yaml file or the farm row there), checked by turbine_description's one
        validator. A turbine_description.TurbineDimensions, or None (the problems recorded)."""
        import turbine_description as td  # the one dimensions type and validator of the stack

        values, complete = {}, True
        for f in td.FIELDS:
            v = (self.int if f.type is int else self.float)(prefix + "/" + f.name)
            complete = complete and v is not None
            values[f.name] = v
        if not complete:
            return None
        d = td.TurbineDimensions(**values)
        problems = td.problems(d)
        for msg in problems:
            self._problems.append(f"{prefix}: {msg}")
        return None if problems else d

    # ------------------------------------------------------------------ the rest
    def ignore(self, key_or_group):
        """Keys (or whole groups, by prefix) read by someone else under this namespace."""
        self._used.add(key_or_group)

    def check(self, ok, message):
        """A cross-field error when `ok` is false (or `ok` is a non-empty validator message)."""
        if isinstance(ok, str):
            if ok:
                self._problems.append(ok)
        elif not ok:
            self._problems.append(message)

    def unknown_keys(self):
        leaves = []

        def walk(v, prefix):
            if isinstance(v, dict):
                for k, x in v.items():
                    walk(x, f"{prefix}/{k}" if prefix else str(k))
            elif prefix:
                leaves.append(prefix)

        walk(self.tree, "")
        return [leaf for leaf in leaves
                if not any(leaf == u or leaf.startswith(u + "/") for u in self._used)]

    def problems(self):
        return list(self._problems) + [
            f"{k}: unknown parameter under {self.namespace} (a typo? not read by {self.node})"
            for k in self.unknown_keys()]

    def summary(self):
        return f"{self.node}: parameters from {self.namespace}:" + "".join(
            f"\n  {k} = {v!r}" for k, v in self.values.items())

    def finish(self, log=None):
        """Logs the loaded values (with `log`, e.g. rospy.loginfo) and raises ParamError on any problem."""
        if log is not None:
            log(self.summary())
        problems = self.problems()
        if problems:
            raise ParamError(self.node, problems)
        return self.values


def load_or_exit(build, node=None):
    """For a rospy node: `build(loader)` reads the keys and returns the config; on any problem the
    errors are logged once with rospy.logfatal and the process exits with status 2."""
    import rospy

    p = StrictLoader.from_rospy(node)
    try:
        try:
            config = build(p)
        except (TypeError, ValueError):
            if not p.problems():
                raise
            config = None  # a bad value reached the config's constructor: report the keys instead
        p.finish(log=rospy.loginfo)
    except ParamError as e:
        rospy.logfatal(str(e))
        sys.exit(2)
    return config
