"""tools/dbc: the bench's DBC for another node id, or for all 16 nodes of a bus.

  tools/dbc --node N [-o FILE] [--dbc SOURCE]      the DBC with node N's ids (0..15)
  tools/dbc --all-nodes [-o FILE] [--dbc SOURCE]   every message for nodes 0..15

Generated from the shipped common/protocol/hil_bench.dbc (node 0): id = message_id * 16 +
node_id, so node N's ids are the node-0 ids + N. With --all-nodes each message appears 16
times, named NAME_NodeN (DBC message names must be unique); comments, attributes and value
tables follow their message. Writes to stdout without -o.
Exit codes: 0 ok, 2 bad arguments or a source that is not the bench's layout.
"""
import argparse
import re
import sys

from .codec import DEFAULT_DBC, NODE_MASK

NODES = 16
_BO = re.compile(r"^BO_ (\d+) (\w+)(\s*:.*)$")
# Lines after the messages that name a message by id.
_BY_ID = re.compile(r'^(CM_ BO_ |CM_ SG_ |BA_ "[^"]*" BO_ |BA_ "[^"]*" SG_ |VAL_ )(\d+)(\b.*)$')
_FILE_COMMENT = re.compile(r'^CM_ "(.*)";\s*$')


def fail(msg):
    print(f"dbc: {msg}", file=sys.stderr)
    sys.exit(2)


def split(lines):
    """(head, blocks, tail): lines before the first BO_, the BO_ blocks (a BO_ line and its
    SG_ lines), and the lines after the last block."""
    head, blocks, tail = [], [], []
    i = 0
    while i < len(lines) and not _BO.match(lines[i]):
        head.append(lines[i])
        i += 1
    while i < len(lines):
        if _BO.match(lines[i]):
            block = [lines[i]]
            i += 1
            while i < len(lines) and lines[i].startswith(" SG_"):
                block.append(lines[i])
                i += 1
            blocks.append(block)
        elif lines[i].strip() == "" and not tail:
            i += 1
        else:
            tail.extend(lines[i:])
            break
    return head, blocks, tail


def for_nodes(lines, nodes, rename):
    head, blocks, tail = split(lines)
    for block in blocks:
        frame_id = int(_BO.match(block[0]).group(1))
        if frame_id & NODE_MASK:
            fail(f"BO_ {frame_id}: not a node-0 id (the source must be the node-0 DBC)")
    what = (f"node {nodes[0]}" if len(nodes) == 1 else f"all {len(nodes)} nodes "
            f"({nodes[0]}..{nodes[-1]}; message names NAME_NodeN)")
    out = list(head)
    for block in blocks:
        m = _BO.match(block[0])
        for node in nodes:
            name = f"{m.group(2)}_Node{node}" if rename else m.group(2)
            out.append(f"BO_ {int(m.group(1)) + node} {name}{m.group(3)}")
            out.extend(block[1:])
            out.append("")
    out.append("")
    for line in tail:
        comment = _FILE_COMMENT.match(line)
        by_id = _BY_ID.match(line)
        if comment:
            text = comment.group(1).replace("The ids below are node 0;",
                                            f"The ids below are {what} (written by tools/dbc);")
            out.append(f'CM_ "{text}";')
        elif by_id:
            for node in nodes:
                out.append(f"{by_id.group(1)}{int(by_id.group(2)) + node}{by_id.group(3)}")
        else:
            out.append(line)
    return "\n".join(out).rstrip("\n") + "\n"


def main(argv=None):
    ap = argparse.ArgumentParser(prog="tools/dbc", description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    which = ap.add_mutually_exclusive_group(required=True)
    which.add_argument("--node", type=int, metavar="N", help="node id 0..15")
    which.add_argument("--all-nodes", action="store_true", help="nodes 0..15 in one file")
    ap.add_argument("-o", "--output", metavar="FILE", help="write here instead of stdout")
    ap.add_argument("--dbc", default=DEFAULT_DBC, help="the node-0 DBC (default: the shipped one)")
    a = ap.parse_args(argv)
    if a.node is not None and not 0 <= a.node < NODES:
        fail(f"--node {a.node}: node ids are 0..{NODES - 1}")
    try:
        with open(a.dbc, encoding="utf-8") as f:
            lines = f.read().splitlines()
    except OSError as e:
        fail(f"{a.dbc}: {e.strerror}")
    nodes = list(range(NODES)) if a.all_nodes else [a.node]
    text = for_nodes(lines, nodes, rename=a.all_nodes)
    if a.output:
        with open(a.output, "w", encoding="utf-8") as f:
            f.write(text)
    else:
        sys.stdout.write(text)
    return 0
