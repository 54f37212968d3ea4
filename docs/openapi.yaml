# Skywatch HTTP API (served by `skywatch serve`). The contract's table is in
# ../../shared/spec/interfaces.md; this file describes every route the server
# has. tests/server/openapi_test.cc checks real responses against it, so keep
# it in the YAML subset that test reads: block mappings and sequences, flow
# lists of plain words, one-line scalars, no anchors.
openapi: "3.0.3"
info:
  title: Skywatch appliance API
  version: "1"
  description: "JSON over HTTP/1.1 under /api/v1. Errors are {\"error\": \"...\"} with a 4xx/5xx status."
servers:
  - url: /api/v1
security:
  - bearer: []
paths:
  /health:
    get:
      summary: Server and engine health; no token needed.
      security: []
      responses:
        "200":
          description: Health
          content:
            application/json:
              schema:
                $ref: "#/components/schemas/Health"
  /tracks:
    get:
      summary: The live confirmed tracks of the newest frame set.
      responses:
        "200":
          description: Live tracks
          content:
            application/json:
              schema:
                type: array
                items:
                  $ref: "#/components/schemas/Track"
        "401":
          $ref: "#/components/responses/Unauthorized"
  /tracks/history:
    get:
      summary: Stored track points with from <= t <= to (rig clock seconds), ordered by t.
      parameters:
        - name: from
          in: query
          required: true
          schema:
            type: number
        - name: to
          in: query
          required: true
          schema:
            type: number
        - name: id
          in: query
          required: false
          schema:
            type: integer
        - name: limit
          in: query
          required: false
          description: At most this many points (and never more than the server's cap).
          schema:
            type: integer
      responses:
        "200":
          description: Track points
          content:
            application/json:
              schema:
                type: array
                items:
                  $ref: "#/components/schemas/Track"
        "400":
          $ref: "#/components/responses/BadRequest"
        "401":
          $ref: "#/components/responses/Unauthorized"
  /tracks/geojson:
    get:
      summary: The live tracks as a GeoJSON FeatureCollection in WGS84 (RFC 7946; docs/c2.md "GeoJSON").
      description: "One Point feature per live track, coordinates [longitude, latitude, height above the WGS84 ellipsoid] from the site frame's origin (the rig's site, or the demo's c2.site); foreign members t, frame and site (the origin used); 404 when the site has no origin."
      responses:
        "200":
          description: The live tracks
          content:
            application/geo+json:
              schema:
                $ref: "#/components/schemas/TracksGeoJson"
        "401":
          $ref: "#/components/responses/Unauthorized"
        "404":
          $ref: "#/components/responses/NotFound"
  /site:
    get:
      summary: The WGS84 origin of the site frame the server computes WGS84 from (GeoJSON, C2 outputs), or null.
      description: "The running rig's site, or the demo's c2.site; null when the site has none. The console shows the selected track's latitude and longitude from it when the rig document has no site."
      responses:
        "200":
          description: The origin
          content:
            application/json:
              schema:
                type: object
                required: [origin]
                properties:
                  origin:
                    $ref: "#/components/schemas/SiteOrigin"
                    nullable: true
        "401":
          $ref: "#/components/responses/Unauthorized"
  /alerts:
    get:
      summary: Alerts, newest first.
      responses:
        "200":
          description: Alerts
          content:
            application/json:
              schema:
                type: array
                items:
                  $ref: "#/components/schemas/Alert"
        "401":
          $ref: "#/components/responses/Unauthorized"
  /alerts/{id}/ack:
    post:
      summary: Acknowledge an alert (operator or admin). The last open alert of an incident acknowledges the incident too (the stream's incident message says so).
      parameters:
        - name: id
          in: path
          required: true
          schema:
            type: integer
      responses:
        "200":
          description: The acknowledged alert
          content:
            application/json:
              schema:
                $ref: "#/components/schemas/Alert"
        "401":
          $ref: "#/components/responses/Unauthorized"
        "403":
          $ref: "#/components/responses/Forbidden"
        "404":
          $ref: "#/components/responses/NotFound"
        "409":
          description: Already acknowledged
          content:
            application/json:
              schema:
                $ref: "#/components/schemas/Error"
  /rig:
    get:
      summary: The active camera layout, in the rig file format, exactly as it was stored. Header X-Rig-Version names the version.
      responses:
        "200":
          description: rig.json
          content:
            application/json:
              schema:
                $ref: "#/components/schemas/Rig"
        "401":
          $ref: "#/components/responses/Unauthorized"
        "404":
          $ref: "#/components/responses/NotFound"
    put:
      summary: Store a new rig version and make it active (admin). Validated with the engine's rig parser; a bad rig is 400 with the parser's message.
      requestBody:
        required: true
        content:
          application/json:
            schema:
              $ref: "#/components/schemas/Rig"
      responses:
        "200":
          description: Stored
          content:
            application/json:
              schema:
                type: object
                required: [version, cameras, active]
                properties:
                  version:
                    type: integer
                  cameras:
                    type: integer
                  active:
                    type: boolean
        "400":
          $ref: "#/components/responses/BadRequest"
        "401":
          $ref: "#/components/responses/Unauthorized"
        "403":
          $ref: "#/components/responses/Forbidden"
        "413":
          description: Body larger than the server's limit (1 MiB by default)
          content:
            application/json:
              schema:
                $ref: "#/components/schemas/Error"
  /plan:
    post:
      summary: The coverage and accuracy plan of a proposed layout (docs/planning.md), the JSON of `skywatch plan` without the maps. Nothing is stored and the active rig is not changed. Options are read strictly (unknown keys are 400); grid defaults to 50 and is at most 200, at most 8 altitudes; the one-more-camera suggestion only with "suggest" true.
      requestBody:
        required: true
        content:
          application/json:
            schema:
              type: object
              required: [rig]
              properties:
                rig:
                  $ref: "#/components/schemas/Rig"
                options:
                  type: object
                  properties:
                    pixel_sigma_px:
                      type: number
                    altitudes_m:
                      type: array
                      items:
                        type: number
                    extent_m:
                      type: number
                    grid:
                      type: integer
                    centre_m:
                      description: "[x, y] the grid's centre (default: the cameras' mean centre), so that two layouts are compared over the same square"
                      type: array
                      items:
                        type: number
                    drone_size_m:
                      type: number
                    min_pixels:
                      type: number
                    suggest:
                      type: boolean
                    area:
                      type: array
                      items:
                        type: number
      responses:
        "200":
          description: The plan
          content:
            application/json:
              schema:
                $ref: "#/components/schemas/Plan"
        "400":
          $ref: "#/components/responses/BadRequest"
        "401":
          $ref: "#/components/responses/Unauthorized"
  /rig/versions:
    get:
      summary: Every stored rig version, oldest first.
      responses:
        "200":
          description: Versions
          content:
            application/json:
              schema:
                type: array
                items:
                  type: object
                  required: [version, active, changed_by, changed_at]
                  properties:
                    version:
                      type: integer
                    active:
                      type: boolean
                    changed_by:
                      type: string
                    changed_at:
                      type: number
        "401":
          $ref: "#/components/responses/Unauthorized"
  /stream:
    get:
      summary: "WebSocket. Send an Upgrade request; the token goes in the Authorization header or, for browsers, in ?access_token=. On connect a snapshot (the newest tracks frame, health, the newest calibration progress, unacknowledged alerts, the open incidents as incident messages with event updated), then updates. Each text message is a JSON object with type: tracks (Envelope Tracks), alert (Alert + type), health (Health + type), calibration (Calibration + type), candidates (Candidates + type, the newest only for a slow client), recovery (RecoveryStatus + type; the newest one is also in the snapshot), incident (IncidentMessage: an incident created, updated or deleted). A client that does not keep up gets only the newest tracks frame and is closed if it stays behind."
      parameters:
        - name: access_token
          in: query
          required: false
          schema:
            type: string
      responses:
        "101":
          description: Switching protocols (WebSocket)
        "401":
          $ref: "#/components/responses/Unauthorized"
        "426":
          description: A plain GET without the WebSocket upgrade
          content:
            application/json:
              schema:
                $ref: "#/components/schemas/Error"
  /metrics:
    get:
      summary: Prometheus text exposition (per-stage times, fps, drops, clients, tracks, store; for a scaled-out site its edge nodes and the split's added latency).
      responses:
        "200":
          description: Metrics
          content:
            text/plain:
              schema:
                type: string
        "401":
          $ref: "#/components/responses/Unauthorized"
  /tokens:
    get:
      summary: Every token's id, role and label (never the secret); admin.
      responses:
        "200":
          description: Tokens
          content:
            application/json:
              schema:
                type: array
                items:
                  $ref: "#/components/schemas/TokenInfo"
        "401":
          $ref: "#/components/responses/Unauthorized"
        "403":
          $ref: "#/components/responses/Forbidden"
    post:
      summary: Create a token; the secret is in this response only (admin).
      requestBody:
        required: true
        content:
          application/json:
            schema:
              type: object
              required: [role]
              properties:
                role:
                  type: string
                  enum: [viewer, operator, admin]
                label:
                  type: string
      responses:
        "201":
          description: Created
          content:
            application/json:
              schema:
                type: object
                required: [id, token, role, label]
                properties:
                  id:
                    type: integer
                  token:
                    type: string
                  role:
                    type: string
                    enum: [viewer, operator, admin]
                  label:
                    type: string
        "400":
          $ref: "#/components/responses/BadRequest"
        "401":
          $ref: "#/components/responses/Unauthorized"
        "403":
          $ref: "#/components/responses/Forbidden"
  /tokens/{id}:
    delete:
      summary: Revoke a token (admin).
      parameters:
        - name: id
          in: path
          required: true
          schema:
            type: integer
      responses:
        "200":
          description: Revoked
          content:
            application/json:
              schema:
                type: object
                required: [id, revoked]
                properties:
                  id:
                    type: integer
                  revoked:
                    type: boolean
        "401":
          $ref: "#/components/responses/Unauthorized"
        "403":
          $ref: "#/components/responses/Forbidden"
        "404":
          $ref: "#/components/responses/NotFound"
  /audit:
    get:
      summary: The audit log of operator actions, newest first (admin).
      responses:
        "200":
          description: Entries
          content:
            application/json:
              schema:
                type: array
                items:
                  type: object
                  required: [id, at, actor, action, detail]
                  properties:
                    id:
                      type: integer
                    at:
                      type: number
                    actor:
                      type: string
                    action:
                      type: string
                    detail:
                      type: string
        "401":
          $ref: "#/components/responses/Unauthorized"
        "403":
          $ref: "#/components/responses/Forbidden"
  /zones:
    get:
      summary: The protected zones the alert rules watch (the site config's and those added here).
      responses:
        "200":
          description: Zones
          content:
            application/json:
              schema:
                type: array
                items:
                  $ref: "#/components/schemas/Zone"
        "401":
          $ref: "#/components/responses/Unauthorized"
    post:
      summary: Add a zone (admin). Validated strictly (unknown keys, a self-intersecting polygon, z_min >= z_max are 400); the alert rules use it from the next frame set.
      requestBody:
        required: true
        content:
          application/json:
            schema:
              $ref: "#/components/schemas/Zone"
      responses:
        "201":
          description: Stored, as the server reads it
          content:
            application/json:
              schema:
                $ref: "#/components/schemas/Zone"
        "400":
          $ref: "#/components/responses/BadRequest"
        "401":
          $ref: "#/components/responses/Unauthorized"
        "403":
          $ref: "#/components/responses/Forbidden"
        "409":
          description: A zone with this id exists (PUT /zones/{id} replaces it)
          content:
            application/json:
              schema:
                $ref: "#/components/schemas/Error"
  /zones/{id}:
    put:
      summary: Create or replace the zone with this id (admin); the body's id may be omitted and must otherwise match.
      parameters:
        - name: id
          in: path
          required: true
          schema:
            type: string
      requestBody:
        required: true
        content:
          application/json:
            schema:
              $ref: "#/components/schemas/Zone"
      responses:
        "200":
          description: Replaced
          content:
            application/json:
              schema:
                $ref: "#/components/schemas/Zone"
        "201":
          description: Created
          content:
            application/json:
              schema:
                $ref: "#/components/schemas/Zone"
        "400":
          $ref: "#/components/responses/BadRequest"
        "401":
          $ref: "#/components/responses/Unauthorized"
        "403":
          $ref: "#/components/responses/Forbidden"
    delete:
      summary: Delete a zone (admin). A zone of the site config comes back at the next start.
      parameters:
        - name: id
          in: path
          required: true
          schema:
            type: string
      responses:
        "200":
          description: Deleted
          content:
            application/json:
              schema:
                type: object
                required: [id, deleted]
                properties:
                  id:
                    type: string
                  deleted:
                    type: boolean
        "401":
          $ref: "#/components/responses/Unauthorized"
        "403":
          $ref: "#/components/responses/Forbidden"
        "404":
          $ref: "#/components/responses/NotFound"
  /recovery:
    get:
      summary: "The recovery controller's state (docs/recovery.md \"Console\"): the armed track, the guidance phase, the distance to the pad, the last command. Extension of the spec (docs/server.md \"Recovery\"). A site without a recoverable vehicle answers available false."
      responses:
        "200":
          description: Recovery status
          content:
            application/json:
              schema:
                $ref: "#/components/schemas/RecoveryStatus"
        "401":
          $ref: "#/components/responses/Unauthorized"
  /recovery/arm:
    post:
      summary: Select a live track for recovery and arm (operator or admin; audit-logged). Refused while guidance runs (abort first); after a landing or an abort it starts afresh.
      requestBody:
        required: true
        content:
          application/json:
            schema:
              type: object
              required: [track_id]
              properties:
                track_id:
                  type: integer
      responses:
        "200":
          description: Armed; the new status
          content:
            application/json:
              schema:
                $ref: "#/components/schemas/RecoveryStatus"
        "400":
          $ref: "#/components/responses/BadRequest"
        "401":
          $ref: "#/components/responses/Unauthorized"
        "403":
          $ref: "#/components/responses/Forbidden"
        "404":
          description: No live track with this id
          content:
            application/json:
              schema:
                $ref: "#/components/schemas/Error"
        "409":
          description: Guidance is running
          content:
            application/json:
              schema:
                $ref: "#/components/schemas/Error"
        "503":
          $ref: "#/components/responses/NoRecoveryVehicle"
  /recovery/start:
    post:
      summary: Start guidance on the armed track (operator or admin; audit-logged). The next frame set aligns the vehicle, then approach, descent and the land command follow.
      responses:
        "200":
          description: Started; the status (the phase changes at the next frame set)
          content:
            application/json:
              schema:
                $ref: "#/components/schemas/RecoveryStatus"
        "401":
          $ref: "#/components/responses/Unauthorized"
        "403":
          $ref: "#/components/responses/Forbidden"
        "409":
          description: Not armed, not idle, the track not usable (stale, too uncertain) or the vehicle not heard; the message says which
          content:
            application/json:
              schema:
                $ref: "#/components/schemas/Error"
        "503":
          $ref: "#/components/responses/NoRecoveryVehicle"
  /recovery/abort:
    post:
      summary: "At any moment (operator or admin; audit-logged): while guiding, abort, and a hover set-point goes out at once; otherwise disarm. Never refused."
      responses:
        "200":
          description: The new status
          content:
            application/json:
              schema:
                $ref: "#/components/schemas/RecoveryStatus"
        "401":
          $ref: "#/components/responses/Unauthorized"
        "403":
          $ref: "#/components/responses/Forbidden"
        "503":
          $ref: "#/components/responses/NoRecoveryVehicle"
  /calibration:
    get:
      summary: The calibration wizard's whole state (docs/calibration.md "Wizard"); `step` is where the operator is (cameras, baselines, flight, solve, review, saved).
      responses:
        "200":
          description: Wizard state
          content:
            application/json:
              schema:
                $ref: "#/components/schemas/CalibrationState"
        "401":
          $ref: "#/components/responses/Unauthorized"
        "503":
          description: The site offers no calibration wizard
          content:
            application/json:
              schema:
                $ref: "#/components/schemas/Error"
  /calibration/reset:
    post:
      summary: Start the wizard over (operator); refused (409) while the flight or the solve runs.
      responses:
        "200":
          description: The fresh state
          content:
            application/json:
              schema:
                $ref: "#/components/schemas/CalibrationState"
        "401":
          $ref: "#/components/responses/Unauthorized"
        "403":
          $ref: "#/components/responses/Forbidden"
        "409":
          description: The flight or the solve is running
          content:
            application/json:
              schema:
                $ref: "#/components/schemas/Error"
  /calibration/cameras:
    put:
      summary: "Step 1 (operator): the cameras to calibrate, at least two of the site's; optional `intrinsics_from`, per camera `stored` (the site's intrinsics) or `chessboard` (its fitted chessboard set, 400 if none); optional `intrinsics`, a rig.json object whose cameras' intrinsics replace the stored ones. Later steps that no longer fit are cleared."
      requestBody:
        required: true
        content:
          application/json:
            schema:
              type: object
              required: [cameras]
              properties:
                cameras:
                  type: array
                  items:
                    type: string
                intrinsics:
                  type: object
                intrinsics_from:
                  type: object
      responses:
        "200":
          description: The new state
          content:
            application/json:
              schema:
                $ref: "#/components/schemas/CalibrationState"
        "400":
          $ref: "#/components/responses/BadRequest"
        "401":
          $ref: "#/components/responses/Unauthorized"
        "403":
          $ref: "#/components/responses/Forbidden"
        "409":
          description: The flight or the solve is running
          content:
            application/json:
              schema:
                $ref: "#/components/schemas/Error"
  /calibration/chessboard/{id}/images:
    post:
      summary: "Step 1 (operator): one chessboard image of camera {id} (PNG, JPEG, BMP or TIFF, base64 in `data`; the whole request at most 1 MiB). The board is looked for at once; only its corners are kept. A board other than the set's starts a new set; an image of the same name replaces the earlier one. 400 for a file that is not an image or not the camera's image size; an image without the board is listed with failure `board not found`."
      parameters:
        - name: id
          in: path
          required: true
          schema:
            type: string
      requestBody:
        required: true
        content:
          application/json:
            schema:
              type: object
              required: [name, board, data]
              properties:
                name:
                  type: string
                board:
                  $ref: "#/components/schemas/Chessboard"
                data:
                  type: string
      responses:
        "200":
          description: The camera's chessboard set
          content:
            application/json:
              schema:
                $ref: "#/components/schemas/CalibrationBoardSet"
        "400":
          $ref: "#/components/responses/BadRequest"
        "401":
          $ref: "#/components/responses/Unauthorized"
        "403":
          $ref: "#/components/responses/Forbidden"
  /calibration/chessboard/{id}/calibrate:
    post:
      summary: "Step 1 (operator): fit camera {id}'s intrinsics to its chessboard set (the engine's CalibrateIntrinsics, as `skywatch calibrate intrinsics`); 400 when the board was found in fewer than 3 images. Choose the result with PUT /calibration/cameras intrinsics_from."
      parameters:
        - name: id
          in: path
          required: true
          schema:
            type: string
      responses:
        "200":
          description: The set with its fit (rms_px, params)
          content:
            application/json:
              schema:
                $ref: "#/components/schemas/CalibrationBoardSet"
        "400":
          $ref: "#/components/responses/BadRequest"
        "401":
          $ref: "#/components/responses/Unauthorized"
        "403":
          $ref: "#/components/responses/Forbidden"
  /calibration/chessboard/{id}:
    delete:
      summary: Forget camera {id}'s chessboard images and fit (operator).
      parameters:
        - name: id
          in: path
          required: true
          schema:
            type: string
      responses:
        "200":
          description: The empty set
          content:
            application/json:
              schema:
                $ref: "#/components/schemas/CalibrationBoardSet"
        "400":
          $ref: "#/components/responses/BadRequest"
        "401":
          $ref: "#/components/responses/Unauthorized"
        "403":
          $ref: "#/components/responses/Forbidden"
  /calibration/chessboard/{id}/demo:
    get:
      summary: "The demo site's chessboard images of camera {id}, rendered through the simulator's camera (its cameras have no board to photograph); upload them with POST /calibration/chessboard/{id}/images. 404 on a site without them."
      parameters:
        - name: id
          in: path
          required: true
          schema:
            type: string
      responses:
        "200":
          description: The board and the images
          content:
            application/json:
              schema:
                type: object
                required: [board, images]
                properties:
                  board:
                    $ref: "#/components/schemas/Chessboard"
                  images:
                    type: array
                    items:
                      type: object
                      required: [name, type, data]
                      properties:
                        name:
                          type: string
                        type:
                          type: string
                        data:
                          type: string
        "400":
          $ref: "#/components/responses/BadRequest"
        "401":
          $ref: "#/components/responses/Unauthorized"
        "404":
          $ref: "#/components/responses/NotFound"
  /calibration/baselines:
    put:
      summary: "Step 2 (operator): measured distances between camera centres, at least one, each between two chosen cameras, distance_m > 0."
      requestBody:
        required: true
        content:
          application/json:
            schema:
              type: object
              required: [baselines]
              properties:
                baselines:
                  type: array
                  items:
                    $ref: "#/components/schemas/CalibrationBaseline"
      responses:
        "200":
          description: The new state
          content:
            application/json:
              schema:
                $ref: "#/components/schemas/CalibrationState"
        "400":
          $ref: "#/components/responses/BadRequest"
        "401":
          $ref: "#/components/responses/Unauthorized"
        "403":
          $ref: "#/components/responses/Forbidden"
        "409":
          description: No cameras chosen yet, or the flight or the solve is running
          content:
            application/json:
              schema:
                $ref: "#/components/schemas/Error"
  /calibration/flight:
    get:
      summary: "Step 3: the lamp flight's progress, per-camera counts and last spot, coverage map and guidance."
      responses:
        "200":
          description: Flight
          content:
            application/json:
              schema:
                $ref: "#/components/schemas/CalibrationFlight"
        "401":
          $ref: "#/components/responses/Unauthorized"
    post:
      summary: "Start the lamp flight (operator): spot extraction on the site's flight sources (demo site: the simulated calibration-flight, 2 fps x 30 s); progress as `calibration` stream messages with stage `spots`."
      responses:
        "202":
          description: Started
          content:
            application/json:
              schema:
                $ref: "#/components/schemas/CalibrationFlight"
        "401":
          $ref: "#/components/responses/Unauthorized"
        "403":
          $ref: "#/components/responses/Forbidden"
        "409":
          description: Already running, or no cameras chosen
          content:
            application/json:
              schema:
                $ref: "#/components/schemas/Error"
    delete:
      summary: Stop the running flight (operator); the spots found so far are kept.
      responses:
        "202":
          description: Stopping
          content:
            application/json:
              schema:
                $ref: "#/components/schemas/CalibrationFlight"
        "401":
          $ref: "#/components/responses/Unauthorized"
        "403":
          $ref: "#/components/responses/Forbidden"
        "409":
          description: No flight is running
          content:
            application/json:
              schema:
                $ref: "#/components/schemas/Error"
  /calibration/flight/images:
    get:
      summary: "Step 3: the newest lamp-flight frame of each chosen camera (at most 2 per second, JPEG with its longer side 256 px, base64 in `data`); draw GET /calibration/flight's last_spot on it scaled by width / source_width. Empty before a flight."
      responses:
        "200":
          description: The frames
          content:
            application/json:
              schema:
                type: object
                required: [cameras]
                properties:
                  cameras:
                    type: array
                    items:
                      type: object
                      required: [id, frame, t, width, height, source_width, source_height, data]
                      properties:
                        id:
                          type: string
                        frame:
                          type: integer
                        t:
                          type: number
                        width:
                          type: integer
                        height:
                          type: integer
                        source_width:
                          type: integer
                        source_height:
                          type: integer
                        data:
                          type: string
        "401":
          $ref: "#/components/responses/Unauthorized"
  /calibration/solve:
    post:
      summary: "Step 4 (operator): the extrinsic self-calibration; progress as `calibration` stream messages (bearings, pairwise, bundle_adjustment, scale, done). 400 for a missing baseline, a camera with no spots, too few correspondences."
      responses:
        "202":
          description: Started
          content:
            application/json:
              schema:
                $ref: "#/components/schemas/CalibrationSolve"
        "400":
          $ref: "#/components/responses/BadRequest"
        "401":
          $ref: "#/components/responses/Unauthorized"
        "403":
          $ref: "#/components/responses/Forbidden"
        "409":
          description: The flight or the solve is running, or no cameras chosen
          content:
            application/json:
              schema:
                $ref: "#/components/schemas/Error"
  /calibration/review:
    get:
      summary: "Step 5: per-camera reprojection RMS, residual histogram and residuals, camera poses, the lamp's point cloud, measured vs calibrated baselines."
      responses:
        "200":
          description: Review
          content:
            application/json:
              schema:
                $ref: "#/components/schemas/CalibrationReview"
        "401":
          $ref: "#/components/responses/Unauthorized"
        "409":
          description: Nothing solved yet
          content:
            application/json:
              schema:
                $ref: "#/components/schemas/Error"
  /calibration/save:
    post:
      summary: "Step 6 (operator): the solved rig becomes a new active camera-layout version (GET /rig); audit-logged, the review stored as a calibration report."
      description: "An optional body gives the site's WGS84 origin, saved as the layout's `site` (spec \"Geo-referencing\"), checked as the rig reader checks it (400 naming the field)."
      requestBody:
        required: false
        content:
          application/json:
            schema:
              type: object
              additionalProperties: false
              properties:
                site:
                  type: object
                  required: [lat_deg, lon_deg, alt_m]
                  properties:
                    lat_deg:
                      type: number
                      minimum: -90
                      maximum: 90
                    lon_deg:
                      type: number
                      minimum: -180
                      maximum: 180
                    alt_m:
                      type: number
                      minimum: -12000
                      maximum: 100000
                      description: height above the WGS84 ellipsoid, metres
      responses:
        "200":
          description: Saved
          content:
            application/json:
              schema:
                type: object
                required: [version, active]
                properties:
                  version:
                    type: integer
                  active:
                    type: boolean
        "400":
          $ref: "#/components/responses/BadRequest"
        "401":
          $ref: "#/components/responses/Unauthorized"
        "403":
          $ref: "#/components/responses/Forbidden"
        "409":
          description: Nothing solved, a camera left uncalibrated, or no metric scale
          content:
            application/json:
              schema:
                $ref: "#/components/schemas/Error"
  /calibration/layouts:
    get:
      summary: Every stored camera-layout version, oldest first.
      responses:
        "200":
          description: Versions
          content:
            application/json:
              schema:
                type: array
                items:
                  type: object
                  required: [version, active, changed_by, changed_at, cameras]
                  properties:
                    version:
                      type: integer
                    active:
                      type: boolean
                    changed_by:
                      type: string
                    changed_at:
                      type: number
                    cameras:
                      type: integer
        "401":
          $ref: "#/components/responses/Unauthorized"
  /calibration/layouts/{id}:
    get:
      summary: One stored layout version with its rig.json.
      parameters:
        - name: id
          in: path
          required: true
          schema:
            type: integer
      responses:
        "200":
          description: The version
          content:
            application/json:
              schema:
                type: object
                required: [version, active, changed_by, changed_at, rig]
                properties:
                  version:
                    type: integer
                  active:
                    type: boolean
                  changed_by:
                    type: string
                  changed_at:
                    type: number
                  rig:
                    type: object
        "400":
          $ref: "#/components/responses/BadRequest"
        "401":
          $ref: "#/components/responses/Unauthorized"
        "404":
          $ref: "#/components/responses/NotFound"
  /calibration/layouts/{id}/restore:
    post:
      summary: Make an earlier layout version active again, as a new version (operator; audit-logged).
      parameters:
        - name: id
          in: path
          required: true
          schema:
            type: integer
      responses:
        "200":
          description: Restored
          content:
            application/json:
              schema:
                type: object
                required: [version, restored_from, active]
                properties:
                  version:
                    type: integer
                  restored_from:
                    type: integer
                  active:
                    type: boolean
        "400":
          $ref: "#/components/responses/BadRequest"
        "401":
          $ref: "#/components/responses/Unauthorized"
        "403":
          $ref: "#/components/responses/Forbidden"
        "404":
          $ref: "#/components/responses/NotFound"
  /cameras/{id}/image:
    get:
      summary: "The newest display image of a camera (a downscaled JPEG the engine makes at the site's images_rate_hz, 2 per second by default, at most 320 px on its longer side). Headers: X-Image-Time (rig s), X-Image-Frame (the camera's frame id), X-Source-Width and X-Source-Height (the camera's raw size, the pixels of the candidates), ETag. Extension of the spec (docs/server.md)."
      parameters:
        - name: id
          in: path
          required: true
          schema:
            type: string
        - name: If-None-Match
          in: header
          required: false
          schema:
            type: string
      responses:
        "200":
          description: The image
          content:
            image/jpeg:
              schema:
                type: string
                format: binary
        "204":
          description: A camera of the active rig that has sent no image yet
        "304":
          description: The image is still the one whose ETag was sent in If-None-Match
        "401":
          $ref: "#/components/responses/Unauthorized"
        "404":
          $ref: "#/components/responses/NotFound"
  /incidents:
    get:
      summary: "Incidents, newest first (docs/evidence.md): the alerts of one track close in time, with the media the engine captured. Filters: track (id), from and to (rig s, incidents overlapping), acknowledged (true/false), limit (1..10000, default 100). Extension of the spec."
      parameters:
        - name: track
          in: query
          required: false
          schema:
            type: integer
        - name: from
          in: query
          required: false
          schema:
            type: number
        - name: to
          in: query
          required: false
          schema:
            type: number
        - name: acknowledged
          in: query
          required: false
          schema:
            type: boolean
        - name: limit
          in: query
          required: false
          schema:
            type: integer
      responses:
        "200":
          description: The incidents; thumbnail is the URL of the first snapshot when there is one
          content:
            application/json:
              schema:
                type: array
                items:
                  $ref: "#/components/schemas/Incident"
        "400":
          $ref: "#/components/responses/BadRequest"
        "401":
          $ref: "#/components/responses/Unauthorized"
  /incidents/{id}:
    get:
      summary: One incident with its alerts, media, the track's stored path (10 s either side) and its class history.
      parameters:
        - name: id
          in: path
          required: true
          schema:
            type: integer
      responses:
        "200":
          description: The incident
          content:
            application/json:
              schema:
                $ref: "#/components/schemas/IncidentDetails"
        "401":
          $ref: "#/components/responses/Unauthorized"
        "404":
          $ref: "#/components/responses/NotFound"
    delete:
      summary: Delete an incident and its media files (admin); its alerts stay.
      parameters:
        - name: id
          in: path
          required: true
          schema:
            type: integer
      responses:
        "200":
          description: Deleted
          content:
            application/json:
              schema:
                type: object
                required: [deleted]
                properties:
                  deleted:
                    type: integer
        "401":
          $ref: "#/components/responses/Unauthorized"
        "403":
          $ref: "#/components/responses/Forbidden"
        "404":
          $ref: "#/components/responses/NotFound"
  /incidents/{id}/media/{media_id}:
    get:
      summary: "A medium's bytes (Content-Type image/jpeg for snapshots and crops, video/webm for clips; ETag the SHA-256). A single Range (bytes=a-b, a-, -n) gives 206 with Content-Range, an unsatisfiable one 416. Only media of this incident, by id. Also accepts ?access_token= (for <img> and <video>)."
      parameters:
        - name: id
          in: path
          required: true
          schema:
            type: integer
        - name: media_id
          in: path
          required: true
          schema:
            type: integer
        - name: Range
          in: header
          required: false
          schema:
            type: string
      responses:
        "200":
          description: The whole medium (Accept-Ranges bytes)
        "206":
          description: The requested range
        "401":
          $ref: "#/components/responses/Unauthorized"
        "404":
          $ref: "#/components/responses/NotFound"
        "416":
          description: Range not satisfiable (Content-Range bytes */size)
  /incidents/{id}/export:
    get:
      summary: "The incident as one POSIX tar for hand-over (operator or admin): incident-<id>/incident.json (the details of GET /incidents/{id}, exported_by, exported_at, each medium's file relative to it) and incident-<id>/media/*. Marks the incident exported, which ends an acknowledged incident's protection from the size cap."
      parameters:
        - name: id
          in: path
          required: true
          schema:
            type: integer
      responses:
        "200":
          description: The archive
          content:
            application/x-tar:
              schema:
                type: string
                format: binary
        "401":
          $ref: "#/components/responses/Unauthorized"
        "403":
          $ref: "#/components/responses/Forbidden"
        "404":
          $ref: "#/components/responses/NotFound"
  /incidents/{id}/ack:
    post:
      summary: Acknowledge an incident (operator or admin) and with it its open alerts (each sent as an alert message); an acknowledged incident takes no new alerts and its media are kept over the size cap until it is exported.
      parameters:
        - name: id
          in: path
          required: true
          schema:
            type: integer
      responses:
        "200":
          description: The acknowledged incident
          content:
            application/json:
              schema:
                $ref: "#/components/schemas/Incident"
        "401":
          $ref: "#/components/responses/Unauthorized"
        "403":
          $ref: "#/components/responses/Forbidden"
        "404":
          $ref: "#/components/responses/NotFound"
        "409":
          description: Already acknowledged
          content:
            application/json:
              schema:
                $ref: "#/components/schemas/Error"
  /incidents/{id}/notes:
    put:
      summary: "Replace the operator's notes (operator or admin). Body {\"notes\": \"...\"}, at most 20000 bytes."
      parameters:
        - name: id
          in: path
          required: true
          schema:
            type: integer
      responses:
        "200":
          description: The incident
          content:
            application/json:
              schema:
                $ref: "#/components/schemas/Incident"
        "400":
          $ref: "#/components/responses/BadRequest"
        "401":
          $ref: "#/components/responses/Unauthorized"
        "403":
          $ref: "#/components/responses/Forbidden"
        "404":
          $ref: "#/components/responses/NotFound"
components:
  securitySchemes:
    bearer:
      type: http
      scheme: bearer
  responses:
    BadRequest:
      description: Bad input; the message names the parameter or JSON path
      content:
        application/json:
          schema:
            $ref: "#/components/schemas/Error"
    Unauthorized:
      description: No token, or an invalid or revoked one
      content:
        application/json:
          schema:
            $ref: "#/components/schemas/Error"
    Forbidden:
      description: The token's role may not do this
      content:
        application/json:
          schema:
            $ref: "#/components/schemas/Error"
    NotFound:
      description: No such object
      content:
        application/json:
          schema:
            $ref: "#/components/schemas/Error"
    NoRecoveryVehicle:
      description: The site has no recoverable vehicle (no recovery controller)
      content:
        application/json:
          schema:
            $ref: "#/components/schemas/Error"
  schemas:
    SiteOrigin:
      type: object
      description: The WGS84 origin of the site frame (latitude, longitude, height above the ellipsoid)
      required: [lat_deg, lon_deg, alt_m]
      properties:
        lat_deg:
          type: number
        lon_deg:
          type: number
        alt_m:
          type: number
    Error:
      type: object
      required: [error]
      properties:
        error:
          type: string
    Vector3:
      type: array
      minItems: 3
      maxItems: 3
      items:
        type: number
    Track:
      type: object
      description: A track (GET /tracks, the tracks message) or a stored track point (GET /tracks/history); points stored before classes existed read as unknown, 1
      required: [id, t, position, velocity, covariance, state, class, class_score]
      properties:
        id:
          type: integer
        t:
          type: number
          description: Rig clock seconds
        position:
          $ref: "#/components/schemas/Vector3"
        velocity:
          $ref: "#/components/schemas/Vector3"
        covariance:
          type: array
          description: Position covariance, row-major, square metres
          minItems: 9
          maxItems: 9
          items:
            type: number
        state:
          type: string
        class:
          type: string
          enum: [drone, bird, aircraft, unknown]
          description: The track's class, fused over its cameras and frames with 3D evidence (docs/tracking.md "Track class")
        class_score:
          type: number
          description: Probability of that class in [0, 1]; for unknown 1 - the most likely named class's probability, 1 when the track has no class evidence (no classifier)
        merged_with:
          type: array
          items:
            type: integer
          description: Ours, live tracks only, present only while merged. The other tracks whose UAVs share one blob with this one's this frame (a near-collision); the covariance then includes the group's spread (docs/tracking.md "Near-collisions")
    TracksGeoJson:
      type: object
      required: [type, t, frame, site, features]
      properties:
        type:
          type: string
          enum: [FeatureCollection]
        t:
          type: number
          description: Rig clock seconds of the last track update
        frame:
          type: integer
        site:
          $ref: "#/components/schemas/SiteOrigin"
        features:
          type: array
          items:
            type: object
            required: [type, id, geometry, properties]
            properties:
              type:
                type: string
                enum: [Feature]
              id:
                type: integer
              geometry:
                type: object
                required: [type, coordinates]
                properties:
                  type:
                    type: string
                    enum: [Point]
                  coordinates:
                    type: array
                    description: Longitude and latitude (degrees), height above the WGS84 ellipsoid (metres)
                    minItems: 3
                    maxItems: 3
                    items:
                      type: number
              properties:
                type: object
                required: [id, t, state, class, class_score, position_site, velocity_enu, course_deg, speed_mps, horizontal_error_m, vertical_error_m]
                properties:
                  id:
                    type: integer
                  t:
                    type: number
                  state:
                    type: string
                  class:
                    type: string
                    enum: [drone, bird, aircraft, unknown]
                  class_score:
                    type: number
                  position_site:
                    $ref: "#/components/schemas/Vector3"
                  velocity_enu:
                    $ref: "#/components/schemas/Vector3"
                  course_deg:
                    type: number
                    description: Degrees clockwise from true north at the target
                  speed_mps:
                    type: number
                    description: Ground speed
                  horizontal_error_m:
                    type: number
                    description: 1-sigma, the larger axis of the east-north covariance
                  vertical_error_m:
                    type: number
                    description: 1-sigma
    Tracks:
      type: object
      description: WebSocket message of type tracks, one per frame set
      required: [type, t, frame, seq, tracks]
      properties:
        type:
          type: string
          enum: [tracks]
        t:
          type: number
        frame:
          type: integer
        seq:
          type: integer
          description: Increases by one per frame the server sent to anyone; a gap means this client skipped frames
        tracks:
          type: array
          items:
            $ref: "#/components/schemas/Track"
    Incident:
      type: object
      description: The alerts of one track close in time, or of tracks close in time and space (a swarm; docs/evidence.md "Incidents")
      required: [id, track_id, track_ids, first_t, last_t, created_at, alert_count, media_count, media_bytes, acknowledged, notes, exported]
      properties:
        id:
          type: integer
        track_id:
          type: integer
          description: The track whose alert (or medium) opened it
        track_ids:
          type: array
          description: Every track of its alerts, ascending (track_id included)
          items:
            type: integer
        first_t:
          type: number
        last_t:
          type: number
        created_at:
          type: number
        alert_count:
          type: integer
        media_count:
          type: integer
        media_bytes:
          type: integer
        acknowledged:
          type: boolean
        acknowledged_by:
          type: string
        acknowledged_at:
          type: number
        notes:
          type: string
        exported:
          type: boolean
        exported_at:
          type: number
        thumbnail:
          type: string
    Media:
      type: object
      required: [id, track_id, camera, kind, content_type, bytes, sha256, t, duration_s, frames, width, height, box, file, url]
      properties:
        id:
          type: integer
        track_id:
          type: integer
          description: The track it shows (an incident of several tracks has media of each; 0 for media stored before it was kept)
        camera:
          type: string
        kind:
          type: string
          description: snapshot (the frame nearest the alert, target boxed), crop (the target at the ring buffer's resolution) or clip (WebM/VP8, pre_s before to post_s after)
        content_type:
          type: string
        bytes:
          type: integer
        sha256:
          type: string
        t:
          type: number
        duration_s:
          type: number
        frames:
          type: integer
        width:
          type: integer
        height:
          type: integer
        box:
          type: array
          description: the target in the medium's pixels, x y w h
          items:
            type: number
        file:
          type: string
        url:
          type: string
    IncidentDetails:
      type: object
      required: [id, track_id, track_ids, first_t, last_t, alert_count, media_count, acknowledged, notes, exported, may_edit, may_delete, alerts, media, path, class_history, tracks]
      properties:
        id:
          type: integer
        track_id:
          type: integer
        track_ids:
          type: array
          items:
            type: integer
        first_t:
          type: number
        last_t:
          type: number
        alert_count:
          type: integer
        media_count:
          type: integer
        acknowledged:
          type: boolean
        notes:
          type: string
        exported:
          type: boolean
        may_edit:
          type: boolean
          description: The caller's role may acknowledge, annotate and export it (operator or admin)
        may_delete:
          type: boolean
          description: The caller's role may delete it (admin)
        alerts:
          type: array
          items:
            $ref: "#/components/schemas/Alert"
        media:
          type: array
          items:
            $ref: "#/components/schemas/Media"
        path:
          type: array
          items:
            type: object
            required: [t, position]
            properties:
              t:
                type: number
              position:
                $ref: "#/components/schemas/Vector3"
        class_history:
          type: array
          description: The opening track's (track_id) class changes
          items:
            $ref: "#/components/schemas/ClassChange"
        tracks:
          type: array
          description: Every track of the incident (track_ids order), its stored path from 10 s before the first to 10 s after the last alert and its class changes
          items:
            type: object
            required: [track_id, path, class_history]
            properties:
              track_id:
                type: integer
              path:
                type: array
                items:
                  type: object
                  required: [t, position]
                  properties:
                    t:
                      type: number
                    position:
                      $ref: "#/components/schemas/Vector3"
              class_history:
                type: array
                items:
                  $ref: "#/components/schemas/ClassChange"
    ClassChange:
      type: object
      required: [t, class, class_score]
      properties:
        t:
          type: number
        class:
          type: string
        class_score:
          type: number
    Alert:
      type: object
      required: [id, t, kind, track_id, zone, message, acknowledged]
      properties:
        id:
          type: integer
        t:
          type: number
        kind:
          type: string
          description: "zone_entry, predicted_entry (will enter within the rules' horizon at its current velocity) or loiter"
        track_id:
          type: integer
        zone:
          type: string
        message:
          type: string
        acknowledged:
          type: boolean
        acknowledged_by:
          type: string
        acknowledged_at:
          type: number
        incident_id:
          type: integer
          description: The incident the store grouped the alert into (absent when it is in none, e.g. after the incident was deleted)
        position:
          $ref: "#/components/schemas/Vector3"
          description: Where the track was when the alert fired (absent for alerts stored before it was kept)
    CameraHealth:
      type: object
      required: [id, state, fps, drops, last_frame_age_s]
      properties:
        id:
          type: string
        state:
          type: string
        fps:
          type: number
        drops:
          type: integer
        last_frame_age_s:
          type: number
    Health:
      type: object
      required: [status, cameras, fps, stages, engine, warnings, clients, store]
      properties:
        status:
          type: string
          enum: [ok, warning]
          description: warning when the store has a problem (disk nearly full, points not stored)
        cameras:
          type: array
          items:
            $ref: "#/components/schemas/CameraHealth"
        fps:
          type: number
        stages:
          type: array
          items:
            type: object
            required: [stage, mean_ms, p99_ms]
            properties:
              stage:
                type: string
              mean_ms:
                type: number
              p99_ms:
                type: number
        engine:
          type: string
          enum: [none, running, stale]
        warnings:
          type: array
          items:
            type: string
        clients:
          type: integer
        store:
          type: object
          required: [queued_points, written_points, dropped_points, db_bytes, disk_free_bytes]
          properties:
            queued_points:
              type: integer
            written_points:
              type: integer
            dropped_points:
              type: integer
            db_bytes:
              type: integer
            disk_free_bytes:
              type: integer
        c2:
          type: array
          description: only when the site config has a "c2" section (docs/c2.md "Live outputs")
          items:
            type: object
            required: [kind, transport, address, connected, frames, sent, lost, dropped_frames, last_error, epoch]
            properties:
              kind:
                type: string
                enum: [cot, sapient, asterix]
              transport:
                type: string
                enum: [udp, tcp]
              address:
                type: string
              connected:
                type: boolean
                description: tcp: a connection is up; udp: the socket is open
              frames:
                type: integer
                description: frame sets encoded
              session:
                type: string
                description: "sapient only: not connected, awaiting registration ack, registered, registration rejected"
              epoch:
                type: string
                nullable: true
                description: UTC (ISO 8601, ms) of t = 0 on the rig clock, fixed at the first track update; null before it
              sent:
                type: integer
                description: messages sent (CoT events, CAT062 blocks, SAPIENT messages)
              lost:
                type: integer
                description: messages that could not be sent (receiver down, send timeout; SAPIENT also before the peer's RegistrationAck)
              dropped_frames:
                type: integer
                description: frame sets dropped from the output's full queue (the engine never waits)
              last_error:
                type: string
        nodes:
          type: array
          description: only for a scaled-out site (the "mqtt" source, docs/scale-out.md "Fusion node"), its edge nodes
          items:
            type: object
            required: [id, state, clock_offset_ms, messages, rejected, cameras]
            properties:
              id:
                type: string
              state:
                type: string
                enum: [online, offline, lost, clock, unknown]
                description: lost is the node's last will (crash, kill, link down); clock, its clock beyond clock_tolerance_ms (its frames are not fused)
              clock_offset_ms:
                type: number
                description: estimated, its clock minus the fusion node's (the lower envelope of arrival - sent over its last 64 messages)
              messages:
                type: integer
                description: candidate messages accepted
              rejected:
                type: integer
                description: messages dropped (unparsable, unknown camera, clock beyond the tolerance)
              cameras:
                type: array
                items:
                  type: string
        split_latency:
          type: object
          description: only for a scaled-out site, the latency the split adds per frame set (docs/scale-out.md "Added latency of the split") - the set's last candidate message published by its edge to the set complete and handed to fusion, on the fusion node's clock (each edge's send time moved by its estimated clock offset, so the fastest trip of its window is left out); percentiles over the last 1024 sets
          required: [sets, p50_ms, p99_ms, max_ms]
          properties:
            sets:
              type: integer
              description: frame sets measured since the start
            p50_ms:
              type: number
            p99_ms:
              type: number
            max_ms:
              type: number
    IncidentMessage:
      type: object
      description: "Stream message incident: an alert or evidence went into an incident (created when it is all the incident holds, else updated), or an operator changed it through the incident routes (ack, notes, export: updated; delete: deleted). Extension of the spec (docs/server.md)."
      required: [type, event, id]
      properties:
        type:
          type: string
          enum: [incident]
        event:
          type: string
          enum: [created, updated, deleted]
        id:
          type: integer
        incident:
          $ref: "#/components/schemas/Incident"
          description: The incident as GET /incidents lists it now; absent when deleted
    Calibration:
      type: object
      required: [t, stage, progress, message]
      properties:
        t:
          type: number
        stage:
          type: string
        progress:
          type: number
        message:
          type: string
    Candidates:
      type: object
      description: "Stream message candidates (+ type): each rig camera's 2D candidates of one frame set (at most 10 per second) and what association made of them. Extension of the spec (docs/server.md)."
      required: [t, frame, cameras]
      properties:
        t:
          type: number
        frame:
          type: integer
        cameras:
          type: array
          items:
            type: object
            required: [camera, candidates]
            properties:
              camera:
                type: string
              candidates:
                type: array
                items:
                  type: object
                  required: [x, y, w, h, score]
                  properties:
                    x:
                      type: number
                    y:
                      type: number
                    w:
                      type: number
                    h:
                      type: number
                    score:
                      type: number
                    point:
                      type: integer
                      description: Index of the 3D point of this frame set the candidate was triangulated into (absent when none)
                    track_id:
                      type: integer
                      description: The confirmed track that point was assigned to (absent when none)
    Plan:
      type: object
      description: plan.json (docs/planning.md); grids are n rows (south to north) of n cells (west to east), null where blind
      required: [version, pixel_sigma_px, target, grid, cameras, summary, altitudes, suggestion]
      properties:
        version:
          type: integer
        pixel_sigma_px:
          type: number
        target:
          type: object
          required: [size_m, min_pixels]
        grid:
          type: object
          required: [n, extent_m, step_m, x_min, y_min]
          properties:
            n:
              type: integer
            extent_m:
              type: number
            step_m:
              type: number
            x_min:
              type: number
            y_min:
              type: number
        cameras:
          type: array
          items:
            type: object
            required: [id, position, detection_range_m]
            properties:
              id:
                type: string
              position:
                type: array
                items:
                  type: number
        summary:
          type: object
          required: [bound_rms_stats, blind_fraction]
        altitudes:
          type: array
          items:
            type: object
            required: [altitude_m, blind_fraction, covered_fraction, bound_rms_stats, bound_worst_axis_stats, views, detectable_views, bound_rms_m, bound_worst_axis_m]
            properties:
              altitude_m:
                type: number
              blind_fraction:
                type: number
              views:
                type: array
                items:
                  type: array
                  items:
                    type: integer
              bound_rms_m:
                type: array
                items:
                  type: array
                  items:
                    type: number
                    nullable: true
              bound_worst_axis_m:
                type: array
                items:
                  type: array
                  items:
                    type: number
                    nullable: true
        suggestion:
          type: object
          nullable: true
          required: [position, tilt_deg, tilt_azimuth_deg, R_wc, median_bound_rms_m_before, median_bound_rms_m_after]
    Rig:
      type: object
      description: The rig file format of the spec
      required: [cameras]
      properties:
        version:
          type: integer
        cameras:
          type: array
          items:
            type: object
            required: [id, model, width, height, intrinsics]
            properties:
              id:
                type: string
              model:
                type: string
              width:
                type: integer
              height:
                type: integer
              modality:
                type: string
                enum: [visible, thermal, mono-visible]
                description: Optional; what the camera sees, which picks the classifier's weights and the detector (docs/classification.md "Modalities"); absent = guessed from the frames
    Zone:
      description: A protected volume in the world frame (metres, z up), a prism over a simple polygon or a vertical cylinder, between z_min and z_max
      oneOf:
        - $ref: "#/components/schemas/PrismZone"
        - $ref: "#/components/schemas/CylinderZone"
    PrismZone:
      type: object
      required: [id, type, polygon, z_min, z_max]
      properties:
        id:
          type: string
          description: 1 to 64 characters of A-Z a-z 0-9 _ - .
        type:
          type: string
          enum: [prism]
        polygon:
          type: array
          minItems: 3
          items:
            type: array
            minItems: 2
            maxItems: 2
            items:
              type: number
        z_min:
          type: number
        z_max:
          type: number
        classes:
          type: array
          description: The classes of the tracks this zone alerts on (default [drone, unknown]); docs/alerts.md "Classes"
          minItems: 1
          items:
            type: string
            enum: [drone, bird, aircraft, unknown]
        unknown_min_score:
          type: number
          description: An unknown track alerts only with a class_score of at least this (default 0.5, every unknown track)
    CylinderZone:
      type: object
      required: [id, type, center, radius, z_min, z_max]
      properties:
        id:
          type: string
        type:
          type: string
          enum: [cylinder]
        center:
          type: array
          minItems: 2
          maxItems: 2
          items:
            type: number
        radius:
          type: number
        z_min:
          type: number
        z_max:
          type: number
        classes:
          type: array
          description: The classes of the tracks this zone alerts on (default [drone, unknown]); docs/alerts.md "Classes"
          minItems: 1
          items:
            type: string
            enum: [drone, bird, aircraft, unknown]
        unknown_min_score:
          type: number
          description: An unknown track alerts only with a class_score of at least this (default 0.5, every unknown track)
    Zones:
      type: object
      description: WebSocket message of type zones, sent to every client after a zone is created, replaced or deleted
      required: [type, zones]
      properties:
        type:
          type: string
          enum: [zones]
        zones:
          type: array
          items:
            $ref: "#/components/schemas/Zone"
    TokenInfo:
      type: object
      required: [id, role, label, created_at, revoked]
      properties:
        id:
          type: integer
        role:
          type: string
        label:
          type: string
        created_at:
          type: number
        revoked:
          type: boolean
    RecoveryStatus:
      type: object
      description: "GET /recovery, the commands' replies and the WebSocket message of type recovery (sent when the status changes: every frame set while a track is armed, and on every command). Fields that are not known are absent: track_id when not armed, position and the distances without a live track, heartbeat_age_s for a vehicle never heard, vehicle_position when the vehicle reports none."
      required: [available, t, armed, track_usable, phase, reason, pad, command, vehicle]
      properties:
        type:
          type: string
          enum: [recovery]
        available:
          type: boolean
          description: false when the site has no recoverable vehicle
        t:
          type: number
          description: Rig clock seconds of the latest frame set
        armed:
          type: boolean
        track_id:
          type: integer
        track_usable:
          type: boolean
          description: The armed track is live, fresh and certain enough to guide on
        phase:
          type: string
          enum: [idle, align, approach, descend, land, landed, hold, abort]
        reason:
          type: string
          description: Why the last transition happened (e.g. "operator start", "track stale", "track lost during hold - no track", "operator abort")
        position:
          $ref: "#/components/schemas/Vector3"
        pad:
          $ref: "#/components/schemas/Vector3"
        distance_horizontal_m:
          type: number
        distance_vertical_m:
          type: number
          description: Height of the track above the pad
        command:
          type: object
          required: [velocity, yaw_rate_rps, land_sent]
          properties:
            velocity:
              $ref: "#/components/schemas/Vector3"
            yaw_rate_rps:
              type: number
            land_sent:
              type: boolean
        vehicle:
          type: string
          description: The vehicle link, e.g. "simulated" or "mavlink udp:192.168.1.20:14550"
        heartbeat_age_s:
          type: number
        vehicle_position:
          $ref: "#/components/schemas/Vector3"
          description: Where the vehicle says it is (its own estimate; guidance flies on the track)
        may_command:
          type: boolean
          description: GET and the command replies only - whether the caller's token may arm, start and abort
    CalibrationBaseline:
      type: object
      required: [a, b, distance_m]
      properties:
        a:
          type: string
        b:
          type: string
        distance_m:
          type: number
    CalibrationSolve:
      type: object
      required: [status, stage, progress]
      properties:
        status:
          type: string
          enum: [idle, running, done, failed]
        stage:
          type: string
        progress:
          type: number
    CalibrationFlight:
      type: object
      required: [status, progress, spots, cameras, coverage]
      properties:
        status:
          type: string
          enum: [idle, running, done, cancelled, failed]
        progress:
          type: number
        spots:
          type: integer
        cameras:
          type: array
          items:
            type: object
            required: [id, frames, spots, last_spot]
            properties:
              id:
                type: string
              frames:
                type: integer
              spots:
                type: integer
              last_spot:
                type: object
                nullable: true
        coverage:
          type: object
          nullable: true
          required: [correspondences, target, enough, guidance, cameras]
          properties:
            correspondences:
              type: integer
            target:
              type: integer
            enough:
              type: boolean
            guidance:
              type: array
              items:
                type: string
            cameras:
              type: array
              items:
                type: object
                required: [id, spots, grid, cells, in_view, fraction, empty_regions]
                properties:
                  id:
                    type: string
                  spots:
                    type: integer
                  grid:
                    type: integer
                  cells:
                    type: array
                    items:
                      type: integer
                  in_view:
                    type: array
                    items:
                      type: integer
                  fraction:
                    type: number
                  empty_regions:
                    type: array
                    items:
                      type: string
    CalibrationState:
      type: object
      required: [step, site, site_cameras, cameras, baselines, flight, solve, saved_version, demo_chessboards, error]
      properties:
        step:
          type: string
          enum: [cameras, baselines, flight, solve, review, saved]
        site:
          type: string
        site_cameras:
          type: array
          items:
            type: object
            required: [id, model, width, height, fov_deg, params, intrinsics_from, chessboard]
            properties:
              id:
                type: string
              intrinsics_from:
                type: string
                enum: [stored, chessboard, uploaded]
              chessboard:
                $ref: "#/components/schemas/CalibrationBoardSet"
                nullable: true
              model:
                type: string
              width:
                type: integer
              height:
                type: integer
              fov_deg:
                type: number
                nullable: true
              params:
                type: array
                items:
                  type: number
        cameras:
          type: array
          items:
            type: string
        baselines:
          type: array
          items:
            $ref: "#/components/schemas/CalibrationBaseline"
        flight:
          $ref: "#/components/schemas/CalibrationFlight"
        solve:
          $ref: "#/components/schemas/CalibrationSolve"
        saved_version:
          type: integer
          nullable: true
        demo_chessboards:
          type: boolean
        discovered_cameras:
          description: the cameras Aravis finds on the machine (Aravis sites; empty elsewhere), rescanned at most every 10 s
          type: array
          items:
            type: object
            required: [id, vendor, model, serial, address, protocol, camera]
            properties:
              id:
                type: string
              vendor:
                type: string
              model:
                type: string
              serial:
                type: string
              address:
                type: string
              protocol:
                type: string
              camera:
                description: the site camera configured with this device
                type: string
                nullable: true
        error:
          type: string
          nullable: true
    Chessboard:
      type: object
      required: [cols, rows, square_m]
      properties:
        cols:
          type: integer
        rows:
          type: integer
        square_m:
          type: number
    CalibrationBoardSet:
      type: object
      required: [board, images, found, min_views, rms_px, first_stage_rms_px, params]
      properties:
        board:
          $ref: "#/components/schemas/Chessboard"
        images:
          type: array
          items:
            type: object
            required: [name, found, used, failure, rms_px]
            properties:
              name:
                type: string
              found:
                type: boolean
              used:
                type: boolean
              failure:
                type: string
                nullable: true
              rms_px:
                type: number
                nullable: true
        found:
          type: integer
        min_views:
          type: integer
        rms_px:
          type: number
          nullable: true
        first_stage_rms_px:
          type: number
          nullable: true
        params:
          type: array
          nullable: true
          items:
            type: number
    CalibrationReview:
      type: object
      required: [cameras, histogram_bin_px, points, num_points, baselines, metric_scale, baseline_rms_m, rig]
      properties:
        rig:
          description: The solved layout (a rig.json, spec "Rig file"); what save makes active.
          type: object
        cameras:
          type: array
          items:
            type: object
            required: [id, calibrated, status, reprojection_rms_px, spots, inliers, outliers, coverage, width, height, position, rotation, histogram, residuals]
            properties:
              id:
                type: string
              calibrated:
                type: boolean
              status:
                type: string
              reprojection_rms_px:
                type: number
                nullable: true
              spots:
                type: integer
              inliers:
                type: integer
              outliers:
                type: integer
              coverage:
                type: number
              width:
                type: integer
              height:
                type: integer
              position:
                type: array
                nullable: true
                items:
                  type: number
              rotation:
                type: array
                nullable: true
                items:
                  type: number
              histogram:
                type: array
                items:
                  type: integer
              residuals:
                type: array
                items:
                  type: array
                  items:
                    type: number
        histogram_bin_px:
          type: number
        points:
          type: array
          items:
            type: array
            items:
              type: number
        num_points:
          type: integer
        baselines:
          type: array
          items:
            type: object
            required: [a, b, measured_m, calibrated_m, error_m]
            properties:
              a:
                type: string
              b:
                type: string
              measured_m:
                type: number
              calibrated_m:
                type: number
                nullable: true
              error_m:
                type: number
                nullable: true
        metric_scale:
          type: boolean
        baseline_rms_m:
          type: number
          nullable: true
