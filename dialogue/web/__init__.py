"""The operator's web page: `python -m dialogue.web --server URL` serves a live map, the robot's
internal state over time, a visitor chat (the same dialogue session as `python -m dialogue`)
and operator controls, and forwards the page's robot-API calls to the robot server (adding the
token on the server side). Like the chat, it reaches the robot only over HTTP."""
