"""The browser view (`oodsim serve`): reads the simulation's state stream, never the other way round.

frames   JSON-ready world and state frames built from a Simulation, a run folder or a DIS receiver
sources  the live runner (simulation thread, real-time pacing), replay and DIS sources
hub      fan-out to browsers: one newest-wins slot per client, events kept by sequence number
protocol validation of what a browser may send
inspection the decision panel's look at one entity's CLIPS facts and the agenda (live only)
server   the Starlette app (page, static files, websocket) and uvicorn start-up
"""
