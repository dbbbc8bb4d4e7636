"""``flexsat schema [-o FILE]``: the JSON Schema of the model file (model/json_schema.py), for
editors that complete and check TOML as it is typed (docs/model-format.md#editor)."""

import json
import sys
from pathlib import Path

from .model import ModelError
from .model.json_schema import json_schema


def add_parser(sub):
    p = sub.add_parser("schema", help="write the JSON Schema of the model file (for editor "
                       "completion and checking: taplo, Even Better TOML)")
    p.add_argument("-o", "--output", metavar="FILE",
                   help="write it to FILE (default: standard output)")
    p.add_argument("--force", action="store_true", help="overwrite an existing FILE")
    p.set_defaults(func=cmd_schema)


def cmd_schema(args):
    text = json.dumps(json_schema(), indent=2) + "\n"
    if args.output is None:
        sys.stdout.write(text)
        return 0
    out = Path(args.output)
    if out.exists() and not args.force:
        raise ModelError("-o", f"{out} exists: --force overwrites it")
    try:
        out.write_text(text)
    except OSError as exc:
        raise ModelError("-o", f"cannot write {out}: {exc}") from None
    print(f"schema: {out}")
    return 0
