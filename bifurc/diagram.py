"""Bifurcation diagram: a networkx graph of branches and special points (built on first use).

Nodes are the special points and end points of the branches (a branch point
found on two branches is one node); edges are the pieces of branches between
consecutive nodes, so a branch is the chain of edges carrying its index.
"""
from __future__ import annotations

import numpy as np

from .continuation.branch import Branch

__all__ = ["BifurcationDiagram"]


class BifurcationDiagram:
    """Branches (edges) joined at their special points (nodes).

    Attributes
    ----------
    graph : networkx.MultiGraph
        Node attributes: ``kind``, ``lam``, ``state`` (array), ``params``
        (array), ``data`` (dict), ``branches`` (indices). Edge attributes:
        ``branch`` (index into :attr:`branches`), ``start``, ``stop`` (point
        indices on that branch, inclusive).
    branches : list of Branch
    labels : list of str
        One per branch.
    tol : float
        Two special points of the same kind closer than ``tol`` (max norm over
        state and parameters) are one node.
    """

    def __init__(self, tol: float = 1e-6):
        if not tol > 0:
            raise ValueError(f"BifurcationDiagram tol = {tol!r}; expected a positive number")
        self._graph = None
        self._pending: list = []  # branches added before the graph was first asked for
        self.branches: list = []
        self.labels: list = []
        self.tol = float(tol)

    @property
    def graph(self):
        """The networkx graph, built on first access (networkx costs ~0.1 s to import)."""
        if self._graph is None:
            import networkx as nx
            self._graph = nx.MultiGraph()
            for bid in self._pending:
                self._add_to_graph(bid)
            self._pending = []
        return self._graph

    def _node_for(self, kind, lam, state, params, data, branch_id):
        for nid, a in self.graph.nodes(data=True):
            if (a["kind"] == kind and a["state"].shape == state.shape and a["params"].shape == params.shape
                    and np.max(np.abs(a["state"] - state), initial=0) < self.tol
                    and np.max(np.abs(a["params"] - params), initial=0) < self.tol):
                a["branches"].append(branch_id)
                return nid
        nid = self.graph.number_of_nodes()
        self.graph.add_node(nid, kind=kind, lam=float(lam), state=np.asarray(state, float),
                            params=np.asarray(params, float), data=dict(data), branches=[branch_id])
        return nid

    def add_branch(self, branch: Branch, label: str | None = None) -> int:
        """Add a branch; returns its index. Its special points become nodes.

        Each special point without one gets a label (``data["label"]``, 1, 2, ...
        over the whole diagram, continuing after the largest one already in it,
        as AUTO numbers its labelled points): ``bifurc continue --from DIR
        --label N`` restarts from it.
        """
        bid = len(self.branches)
        nxt = 1 + max((int(sp.data["label"]) for b in self.branches for sp in b.special_points
                       if isinstance(sp.data.get("label"), (int, np.integer))), default=0)
        for sp in branch.special_points:
            if not isinstance(sp.data.get("label"), (int, np.integer)):
                sp.data["label"] = nxt
                nxt += 1
        self.branches.append(branch)
        self.labels.append(label or f"{branch.kind or 'branch'} {bid}")
        if self._graph is None:
            self._pending.append(bid)
        else:
            self._add_to_graph(bid)
        return bid

    def _add_to_graph(self, bid):
        branch = self.branches[bid]
        k = len(branch)
        if k == 0:
            return
        # nodes in branch order: start, special points, end (EP points are ends)
        stops = []
        inner = [sp for sp in branch.special_points if sp.kind != "EP"]
        eps = [sp for sp in branch.special_points if sp.kind == "EP"]
        def end_sp(pos):
            for sp in eps:
                if abs(sp.lam - branch.lam[pos]) <= self.tol and np.allclose(sp.state, branch.state[pos]):
                    return sp
            return None
        ends = []
        for pos in (0, k - 1):
            sp = end_sp(pos)
            if sp is not None:
                ends.append((pos, "EP", sp.lam, sp.state, sp.params, sp.data))
            else:
                ends.append((pos, "EP", branch.lam[pos], branch.state[pos], branch.params[pos],
                             {"reason": branch.message_backward if pos == 0 and branch.status_backward
                              else branch.message}))
        stops.append((ends[0][0],) + ends[0][1:])
        for sp in sorted(inner, key=lambda s: s.index):
            stops.append((sp.index, sp.kind, sp.lam, sp.state, sp.params, sp.data))
        stops.append((ends[1][0],) + ends[1][1:])
        prev = None
        for pos, kind, lam, state, params, data in stops:
            nid = self._node_for(kind, lam, np.asarray(state, float), np.asarray(params, float), data, bid)
            if prev is not None:
                self.graph.add_edge(prev[0], nid, branch=bid, start=int(prev[1]), stop=int(min(pos + 1, k - 1)))
            prev = (nid, pos if kind == "EP" else pos + 1)
        return

    def special_points(self, kind: str | None = None) -> list:
        """Node attribute dicts (with ``id``), optionally of one kind, end points excluded unless asked."""
        out = []
        for nid, a in self.graph.nodes(data=True):
            if (kind is None and a["kind"] != "EP") or a["kind"] == kind:
                out.append(dict(a, id=nid))
        return out

    def branch_edges(self, bid: int) -> list:
        """Edges ``(u, v, attrs)`` of one branch, in branch order."""
        es = [(u, v, a) for u, v, a in self.graph.edges(data=True) if a["branch"] == bid]
        return sorted(es, key=lambda e: e[2]["start"])

    def __len__(self):
        return len(self.branches)
