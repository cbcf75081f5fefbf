"""The plant's interfaces for other software: an MCP server (``mcp_server``) for MCP clients.
Each goes over the bus and through the command gateway on the twin, never around it."""
