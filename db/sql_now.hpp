// Private to db/: the one SQL expression every timestamp of the results file is written with,
// ISO 8601 UTC with milliseconds evaluated by SQLite (2025-01-31T12:34:56.789Z), so that they
// all sort as text. A macro so that it joins the SQL string literals it appears in.
#pragma once

#define PF_NOW "strftime('%Y-%m-%dT%H:%M:%fZ', 'now')"
