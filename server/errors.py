"""The API's one error shape, `{"error": {"code", "message", "field"}}`, for every failure:
our own `ApiError`s, pydantic validation errors (400 naming the JSON path), every werkzeug
HTTPException (404, 405, 413, 415 ...), a lost robot (503) and — logged — anything else (500)."""
from __future__ import annotations

import logging
from typing import Any

from flask import Flask, jsonify
from pydantic import ValidationError
from werkzeug.exceptions import HTTPException

from server.backends.base import BackendUnavailable

log = logging.getLogger("polinav.server")

_HTTP_CODES = {400: "bad_request", 401: "unauthorized", 403: "forbidden", 404: "not_found",
               405: "method_not_allowed", 406: "not_acceptable", 409: "conflict",
               413: "payload_too_large", 415: "unsupported_media_type", 429: "too_many_requests",
               500: "internal_error", 501: "not_implemented", 503: "service_unavailable"}

# pydantic error type -> our code; anything not listed is "invalid_value"
_PYDANTIC_CODES = {
    "missing": "missing_field", "extra_forbidden": "unknown_field",
    "finite_number": "not_finite",
    "greater_than": "out_of_range", "greater_than_equal": "out_of_range",
    "less_than": "out_of_range", "less_than_equal": "out_of_range",
    "string_too_short": "out_of_range", "string_too_long": "out_of_range",
    "too_short": "out_of_range", "too_long": "out_of_range",
    "float_type": "wrong_type", "float_parsing": "wrong_type", "int_type": "wrong_type",
    "int_parsing": "wrong_type", "string_type": "wrong_type", "bool_type": "wrong_type",
    "model_type": "wrong_type", "model_attributes_type": "wrong_type", "list_type": "wrong_type",
    "dict_type": "wrong_type", "int_from_float": "wrong_type",
    "string_pattern_mismatch": "invalid_value", "literal_error": "invalid_value",
}


class ApiError(Exception):
    """An error answer: HTTP status, snake_case code, a sentence, and the field it concerns."""

    def __init__(self, status: int, code: str, message: str, field: str | None = None) -> None:
        super().__init__(message)
        self.status, self.code, self.message, self.field = status, code, message, field


def error_body(code: str, message: str, field: str | None = None) -> dict[str, Any]:
    return {"error": {"code": code, "message": message, "field": field}}


def error_response(status: int, code: str, message: str, field: str | None = None):
    response = jsonify(error_body(code, message, field))
    response.status_code = status
    return response


def field_path(loc: tuple, key_last: bool = False) -> str | None:
    """pydantic's loc tuple as a JSON path: ('target', 0, 'x') -> 'target[0].x'. With key_last the
    last part is the client's own key (an unknown field), kept even if it looks like a validator's
    name: a body key "function-" is the client's, and the error must name it."""
    out = ""
    for i, part in enumerate(loc):
        if isinstance(part, int):
            out += f"[{part}]"
        elif (key_last and i == len(loc) - 1) or not str(part).startswith(("function-", "model-")):
            out += ("." if out else "") + str(part)  # (validator names are not fields)
    return out or None


def from_validation_error(exc: ValidationError) -> ApiError:
    """The first error of a pydantic ValidationError as a 400 naming the field."""
    first = exc.errors(include_url=False)[0]
    kind = first.get("type", "")
    field = field_path(tuple(first.get("loc", ())), key_last=kind == "extra_forbidden")
    msg = first.get("msg", "invalid value")
    original = first.get("ctx", {}).get("error")
    where = f"'{field}'" if field else "the body"
    if kind == "value_error" and hasattr(original, "field"):  # schemas.FieldError: our own sentence
        return ApiError(400, "missing_field" if "required" in str(original) else "invalid_value",
                        str(original), original.field)
    if kind == "missing":
        message = f"{where} is required."
    elif kind == "extra_forbidden":
        message = f"{where} is not a known field."
    elif kind == "string_pattern_mismatch":
        message = f"{where} has characters or a form that is not accepted."
    elif kind == "float_type" and type(first.get("input")) is int:  # an integer beyond any float
        return ApiError(400, "out_of_range", f"{where} is a number far out of range.", field)
    else:
        message = f"{where}: {msg[:1].lower() + msg[1:]}."
    return ApiError(400, _PYDANTIC_CODES.get(kind, "invalid_value"), message, field)


def register_error_handlers(app: Flask) -> None:
    @app.errorhandler(ApiError)
    def _api_error(exc: ApiError):
        return error_response(exc.status, exc.code, exc.message, exc.field)

    @app.errorhandler(ValidationError)
    def _validation(exc: ValidationError):
        err = from_validation_error(exc)
        return error_response(err.status, err.code, err.message, err.field)

    @app.errorhandler(BackendUnavailable)
    def _unavailable(exc: BackendUnavailable):
        return error_response(503, "robot_unavailable", f"The robot is unavailable: {exc}")

    @app.errorhandler(HTTPException)
    def _http(exc: HTTPException):
        status = exc.code or 500
        code = _HTTP_CODES.get(status, "http_error")
        messages = {404: "There is no such route; see /api/v1/openapi.json.",
                    405: "This route does not accept that HTTP method.",
                    413: f"The request body is too large (limit {app.config.get('MAX_CONTENT_LENGTH')} bytes)."}
        response = error_response(status, code, messages.get(status, exc.description or exc.name))
        if status == 405 and getattr(exc, "valid_methods", None):
            response.headers["Allow"] = ", ".join(exc.valid_methods)
        return response

    @app.errorhandler(Exception)
    def _unexpected(exc: Exception):
        log.exception("unhandled error")
        return error_response(500, "internal_error", f"Internal error ({type(exc).__name__}); see the server log.")
