"""The command gateway (the one enforcement point in front of the actuator) and its audit log."""

from shopfloor.gateway.audit import AuditError, AuditLog, VerifyResult, load_key, read_records, verify
from shopfloor.gateway.checks import TASK_CHECK, TaskCheck, call_rule_ids, matching_rules
from shopfloor.gateway.core import (
    CHECKS,
    LOCAL,
    RISKS,
    SILENT_NOTICES,
    Approval,
    Gateway,
    GatewayError,
    Verdict,
    approve_from,
    call_hash,
    function_risk,
)

__all__ = [
    "CHECKS",
    "LOCAL",
    "RISKS",
    "SILENT_NOTICES",
    "TASK_CHECK",
    "Approval",
    "AuditError",
    "AuditLog",
    "Gateway",
    "GatewayError",
    "TaskCheck",
    "Verdict",
    "approve_from",
    "VerifyResult",
    "call_hash",
    "call_rule_ids",
    "function_risk",
    "load_key",
    "matching_rules",
    "read_records",
    "verify",
]
