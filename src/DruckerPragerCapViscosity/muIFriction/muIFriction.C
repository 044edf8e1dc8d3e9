/*---------------------------------------------------------------------------*\
  =========                 |
  \\      /  F ield         | foam-bulk: bulk solids in OpenFOAM
   \\    /   O peration     |
    \\  /    A nd           | Built against OpenFOAM v1912 (openfoam.com)
     \\/     M anipulation  |
-------------------------------------------------------------------------------
License
    GNU General Public License v3 or later, as OpenFOAM.

\*---------------------------------------------------------------------------*/

#include "muIFriction.H"
#include "checkedRead.H"
#include "error.H"

// * * * * * * * * * * * * * * Static Data Members * * * * * * * * * * * * * //

const Foam::Enum<Foam::muIFriction::regularisationType>
Foam::muIFriction::regularisationTypeNames
({
    { regularisationType::none, "none" },
    { regularisationType::BarkerGray, "BarkerGray" },
});


// * * * * * * * * * * * * Private Member Functions  * * * * * * * * * * * * //

Foam::scalar Foam::muIFriction::wellPosednessJop(const scalar I) const
{
    const scalar mu = muJop(I);
    return wellPosedness(mu, I*muJopSlope(I)/mu);
}


void Foam::muIFriction::findSwitchPoint(const dictionary& dict)
{
    // C -> mu_s^2 > 0 as I -> 0: step up in I by 1/16 of a decade to the
    // first I where C < 0, then bisect the sign change in log I
    scalar lower = 1e-12;
    scalar upper = -1;
    for (scalar I = lower; I < 1e3; I *= Foam::pow(10.0, 1.0/16.0))
    {
        if (wellPosednessJop(I) < 0)
        {
            upper = I;
            break;
        }
        lower = I;
    }
    if (upper < 0)
    {
        FatalIOErrorInFunction(dict)
            << "DruckerPragerCap: regularisation BarkerGray with mu_s = "
            << muS_ << ", muDelta = " << muDelta_ << ", I0 = " << I0_
            << ": mu(I) is ill posed at every I in [1e-12, 1e3] (C > 0,"
            << " Barker & Gray eq 3.9): expected a larger muDelta"
            << exit(FatalIOError);
    }
    for (label iter = 0; iter < 200 && upper - lower > 1e-14*upper; ++iter)
    {
        const scalar mid = Foam::sqrt(lower*upper);
        if (wellPosednessJop(mid) < 0)
        {
            upper = mid;
        }
        else
        {
            lower = mid;
        }
    }
    I1_ = Foam::sqrt(lower*upper);

    const scalar mu1 = muJop(I1_);
    const scalar nu1 = I1_*muJopSlope(I1_)/mu1;
    alphaC1_ = sqr(mu1)/(2*nu1);
}


// * * * * * * * * * * * * * * * * Constructors  * * * * * * * * * * * * * * //

Foam::muIFriction::muIFriction(const dictionary& coeffs, const scalar muS)
:
    muS_(muS),
    muDelta_(0.28),
    I0_(0.4),
    particleSize_(1),
    rhoS_(1),
    regularisation_(regularisationType::none),
    I1_(0),
    alphaReg_(0),
    alphaC1_(0),
    A_(0)
{
    read(coeffs, muS);
}


// * * * * * * * * * * * * * * Member Functions  * * * * * * * * * * * * * * //

void Foam::muIFriction::read(const dictionary& d, const scalar muS)
{
    using namespace checkedRead;
    muS_ = muS;
    particleSize_ = getChecked(d, "particleSize", above(0), "> 0");
    rhoS_ = getChecked(d, "rhoS", above(0), "> 0");
    muDelta_ =
        getCheckedOrDefault(d, "muDelta", 0.28, atLeast(0), ">= 0");
    I0_ = getCheckedOrDefault(d, "I0", 0.4, above(0), "> 0");
    regularisation_ = getEnum
    (
        d,
        "regularisation",
        regularisationTypeNames,
        regularisationType::none
    );

    I1_ = 0;
    alphaReg_ = 0;
    alphaC1_ = 0;
    A_ = 0;
    if (regularisation_ == regularisationType::BarkerGray)
    {
        findSwitchPoint(d);
        alphaReg_ = getCheckedOrDefault
        (
            d,
            "alphaReg",
            alphaC1_,
            fraction(alphaC1_),
            "> 0 and <= " + Foam::name(alphaC1_)
              + " (alpha_1, the largest well-posed alpha at these mu_s,"
                " muDelta, I0)"
        );
        // eq 6.4: continuity at the switch point
        const scalar exponent = alphaReg_/sqr(muJop(I1_));
        if (exponent > 700)
        {
            FatalIOErrorInFunction(d)
                << "DruckerPragerCap: regularisation BarkerGray with mu_s = "
                << muS_ << ": A_- = I_1 exp(" << exponent << ") overflows:"
                << " expected a larger tanPhiBeta" << exit(FatalIOError);
        }
        A_ = I1_*Foam::exp(exponent);
    }
}


Foam::scalar Foam::muIFriction::I
(
    const scalar gammaDot,
    const scalar p
) const
{
    return gammaDot*particleSize_/Foam::sqrt(max(p, VSMALL)/rhoS_);
}


Foam::scalar Foam::muIFriction::muJop(const scalar I) const
{
    return muS_ + muDelta_/(I0_/I + 1);
}


Foam::scalar Foam::muIFriction::muJopSlope(const scalar I) const
{
    return muDelta_*I0_/sqr(I0_ + I);
}


Foam::scalar Foam::muIFriction::mu(const scalar I) const
{
    if (regularisation_ == regularisationType::BarkerGray && I < I1_)
    {
        // eq 6.3, low-I branch; A_- > I_1^N > I, so the log is positive
        return Foam::sqrt(alphaReg_/Foam::log(A_/max(I, VSMALL)));
    }
    return muJop(I);
}


Foam::scalar Foam::muIFriction::wellPosedness
(
    const scalar mu,
    const scalar nu
)
{
    return 4*sqr(nu) - 4*nu + sqr(mu)*sqr(1 - nu/2);
}


// ************************************************************************* //
