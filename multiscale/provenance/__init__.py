"""Provenance floor: content-addressed records of every run and result, and the hand-off file schema.

Every stage writes into this layer; nothing here imports a stage. Records: :mod:`.records`; hand-off files:
:mod:`.handoff`.
"""
from . import handoff
from .handoff import HandoffError
from .records import RecordError, Store, atoms_hash, canonical_json, code_info, content_id, engine_versions, quantity

__all__ = ["handoff", "HandoffError", "RecordError", "Store", "atoms_hash", "canonical_json", "code_info",
           "content_id", "engine_versions", "quantity"]
