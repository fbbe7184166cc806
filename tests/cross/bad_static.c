/* Must fail scripts/cross/check-no-static: a counter kept in a function-local static. */
unsigned bad_static_count(void);
unsigned bad_static_count(void)
{
    static unsigned calls;
    calls++;
    return calls;
}
