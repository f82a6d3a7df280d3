openapi: 3.0.3
info:
  title: FlexCast cell API (celld)
  version: "1"
  description: |
    The operator API of the casting cell daemon `celld`: HTTP/1.1 JSON routes and a WebSocket
    event stream, served on the cell's io_context (cell/api/http_server.h). `cellctl` is its
    command-line client.

    * Binds 127.0.0.1:8480 by default (`--listen HOST:PORT`, config `listen`).
    * Every route, the WebSocket upgrade included, needs `Authorization: Bearer TOKEN`. The token
      is the first line of the token file: the configured `token_file`, else `STATE_DIR/token`,
      which celld writes (mode 0600, 64 hex digits) when it does not exist. A browser's WebSocket
      cannot set that header, so the upgrade of `/api/events` also takes the token as the
      subprotocol offer `Sec-WebSocket-Protocol: bearer, TOKEN` (JavaScript:
      `new WebSocket(url, ["bearer", token])`; the reply selects `bearer` and never echoes the
      token) or as the query `/api/events?token=TOKEN` (it may end up in proxy logs: prefer the
      subprotocol). Both are compared in constant time; no other route reads them.
    * Bad requests change nothing: 401 missing or wrong token; 400 malformed JSON or a bad value
      (the reply names the `field`); 413 body over 1 MiB; 404 unknown route or command; 405 known
      path, other method; 409 not allowed in the current state (or while celld is starting up).
    * A request (headers and body) must arrive within 30 s and a reply be read within 10 s, or the
      connection is closed; a WebSocket that falls 1024 events behind is closed.
servers:
  - url: http://127.0.0.1:8480
security:
  - bearer: []
paths:
  /api/status:
    get:
      summary: The cell's state and the batch's counts.
      responses:
        "200":
          description: Status.
          content:
            application/json:
              schema: {$ref: "#/components/schemas/Status"}
        "401": {$ref: "#/components/responses/Unauthorized"}
  /api/devices:
    get:
      summary: One snapshot per device.
      responses:
        "200":
          description: Devices by name.
          content:
            application/json:
              schema:
                type: object
                properties:
                  printer: {type: object, additionalProperties: true}
                  dispenser: {type: object, additionalProperties: true}
                  tilt: {type: object, additionalProperties: true}
        "401": {$ref: "#/components/responses/Unauthorized"}
  /api/prompts:
    get:
      summary: The open operator prompts.
      responses:
        "200":
          description: Prompts, oldest first.
          content:
            application/json:
              schema:
                type: array
                items: {$ref: "#/components/schemas/Prompt"}
        "401": {$ref: "#/components/responses/Unauthorized"}
  /api/batches:
    post:
      summary: Submit a batch (Idle until `start`); an Idle batch that never started is replaced.
      requestBody:
        required: true
        content:
          application/json:
            schema:
              type: object
              required: [job_dir, replicas, molds]
              properties:
                job_dir: {type: string, description: "absolute path of a job folder (recipe.json, support.gcode) on the cell's host"}
                replicas: {type: integer, minimum: 1, maximum: 1000000, description: good replicas wanted}
                molds: {type: integer, minimum: 1, description: "molds to use (at most the cell's mold slots)"}
      responses:
        "201": {$ref: "#/components/responses/Accepted"}
        "202": {$ref: "#/components/responses/Accepted"}
        "400": {$ref: "#/components/responses/BadRequest"}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "409": {$ref: "#/components/responses/Conflict"}
        "413": {$ref: "#/components/responses/TooLarge"}
  /api/commands/{name}:
    post:
      summary: A PackML command to the batch.
      description: |
        start (Idle → Starting → Execute), hold (→ Held), unhold (Held/Suspended → Execute),
        suspend, stop (→ Stopped), abort (→ Aborted; poured molds scrapped), reset (Complete,
        Stopped or Aborted → Idle, the batch closed), estop (the emergency stop, then Aborted).
        The body is ignored.
      parameters:
        - name: name
          in: path
          required: true
          schema: {type: string, enum: [start, hold, unhold, suspend, stop, abort, reset, estop]}
      responses:
        "200": {$ref: "#/components/responses/Accepted"}
        "202": {$ref: "#/components/responses/Accepted"}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "404": {$ref: "#/components/responses/NotFound"}
        "409": {$ref: "#/components/responses/Conflict"}
  /api/prompts/{id}:
    post:
      summary: Answer an operator prompt with one of its buttons.
      parameters:
        - name: id
          in: path
          required: true
          schema: {type: string, pattern: "^[A-Za-z0-9._-]{1,128}$"}
      requestBody:
        required: true
        content:
          application/json:
            schema:
              type: object
              required: [answer]
              properties:
                answer: {type: string, enum: [confirm, good, faulty], description: "confirm; good or faulty for a demold"}
      responses:
        "200": {$ref: "#/components/responses/Accepted"}
        "202": {$ref: "#/components/responses/Accepted"}
        "400": {$ref: "#/components/responses/BadRequest"}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "404": {$ref: "#/components/responses/NotFound"}
        "409": {$ref: "#/components/responses/Conflict"}
  /metrics:
    get:
      summary: Prometheus text exposition.
      description: |
        The cell's metrics (states, counts, resin used, device link errors, journal latency)
        followed by the API server's own: `flexcast_api_requests_total{code}`,
        `flexcast_api_connections`, `flexcast_api_event_streams`, `flexcast_api_events_sent_total`,
        `flexcast_api_slow_streams_closed_total`, `flexcast_api_timeouts_total`.
      responses:
        "200":
          description: Metrics.
          content:
            text/plain; version=0.0.4:
              schema: {type: string}
        "401": {$ref: "#/components/responses/Unauthorized"}
  /api/events:
    get:
      summary: WebSocket event stream (send an Upgrade request with the bearer token).
      security:
        - bearer: []
        - bearerSubprotocol: []
        - tokenQuery: []
      parameters:
        - name: token
          in: query
          required: false
          schema: {type: string}
          description: The bearer token, for clients that cannot set headers (browsers).
        - name: Sec-WebSocket-Protocol
          in: header
          required: false
          schema: {type: string, example: "bearer, 0123...cdef"}
          description: |
            `bearer, TOKEN`: the token as the item after `bearer` in the subprotocol offer; the
            101 reply then carries `Sec-WebSocket-Protocol: bearer`.
      description: |
        Text messages, one JSON object each. The first is `{"type": "hello", "status": {...}}`
        (GET /api/status at the time of connecting); then every cell event as it happens, in
        order, each with `type` and `time_s` (cell time): `batch`, `state` (`state`, `reason`),
        `print`, `shot`, `prompt`, `prompt_answered`, `device`, `device_error`, `estop`,
        `recovered`, ... Messages from the client are ignored. Without the token (header,
        subprotocol or query) the upgrade is refused with 401; a plain GET gets 426.
      responses:
        "101": {description: Switching protocols; events follow.}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "426": {description: Not a WebSocket upgrade request.}
components:
  securitySchemes:
    bearer:
      type: http
      scheme: bearer
    bearerSubprotocol:
      type: apiKey
      in: header
      name: Sec-WebSocket-Protocol
      description: "/api/events only: `bearer, TOKEN` (what a browser's WebSocket can send)."
    tokenQuery:
      type: apiKey
      in: query
      name: token
      description: "/api/events only: `?token=TOKEN`."
  schemas:
    Error:
      type: object
      required: [status, error]
      properties:
        status: {type: integer, description: the HTTP status}
        error: {type: string, description: one line for people}
        field: {type: string, description: "with 400: the request field that is wrong (body, job_dir, replicas, molds, answer, id)"}
    Status:
      type: object
      required: [state, batch]
      properties:
        state: {type: string, enum: [Idle, Starting, Execute, Holding, Held, Suspending, Suspended, Stopping, Stopped, Aborting, Aborted, Resetting, Complete]}
        ready: {type: boolean, description: "false while celld reconciles with the devices at start-up (commands get 409)"}
        time_s: {type: number, description: "cell time, s"}
        reason: {type: string, description: why the batch is Held or Suspended}
        open_prompts: {type: integer}
        batch:
          nullable: true
          type: object
          required: [id, target, good, faulty, shots, molds, planned_finish_s]
          properties:
            id: {type: integer}
            job_dir: {type: string}
            target: {type: integer, description: good replicas wanted}
            good: {type: integer}
            faulty: {type: integer}
            scrapped: {type: integer}
            shots: {type: integer}
            molds: {type: integer}
            resin_ml: {type: number}
            planned_finish_s: {type: number, description: "cell time the batch should complete (the dry run's model), s"}
            started_s: {type: number}
            finished_s: {type: number}
    Prompt:
      type: object
      required: [id, text, molds, buttons]
      properties:
        id: {type: string}
        kind: {type: string, enum: [prepare, demold, mold_change, refill, fault]}
        text: {type: string}
        molds: {type: array, items: {type: integer}, description: 1-based mold slots}
        buttons: {type: array, items: {type: string, enum: [confirm, good, faulty]}}
  responses:
    Accepted:
      description: "Done or accepted; the body is the status (or the new batch)."
      content:
        application/json:
          schema: {type: object, additionalProperties: true}
    BadRequest:
      description: Malformed JSON or a bad value; `field` names it.
      content:
        application/json:
          schema: {$ref: "#/components/schemas/Error"}
    Unauthorized:
      description: "Missing or wrong bearer token (reply header WWW-Authenticate: Bearer)."
      content:
        application/json:
          schema: {$ref: "#/components/schemas/Error"}
    NotFound:
      description: Unknown route, command or prompt.
      content:
        application/json:
          schema: {$ref: "#/components/schemas/Error"}
    Conflict:
      description: Not allowed in the current state.
      content:
        application/json:
          schema: {$ref: "#/components/schemas/Error"}
    TooLarge:
      description: Request body over 1 MiB.
      content:
        application/json:
          schema: {$ref: "#/components/schemas/Error"}
