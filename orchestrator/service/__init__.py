"""The HTTP service: the FastAPI app, the fair queue, tokens, the remote client and the web pages.
"""
